#pragma once
// Bilinear interpolation of a plane's ESDF between cell centres (Eq. safety of the paper).
#include "planemap/common/map.hpp"

namespace planemap::runtime {

/// ESDF [m] at plane-frame point p and (optionally) its gradient [m/m]. Beyond the grid's cell
/// centres the value keeps falling with the distance, so the optimiser is pulled back inside.
double esdfBilinear(const PlaneGrid& grid, const Vec2& p, Vec2* gradient = nullptr);

}  // namespace planemap::runtime
