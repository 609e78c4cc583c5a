#pragma once
// Pictures of a map: per plane, its state grid and its ESDF as PNG, with the plane's id and
// kind in the title, a colour legend and a scale bar in metres.
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"

namespace planemap::compiler {

struct RenderConfig {
  int max_image_px = 900;        ///< the longer side of a grid image is at most this [px]
  double esdf_max_m = 2.0;       ///< ESDF colours saturate at this distance [m]
};

/// Pixel layout of a plane image: cell (row, col) covers the square at
/// (margin + col * scale, top + (rows - 1 - row) * scale), so plane +y points up.
struct GridImageLayout {
  int scale_px = 1;  ///< pixels per cell
  int margin_px = 20;
  int top_px = 60;   ///< the title's height
  int width_px = 0, height_px = 0;
  /// Centre pixel of cell (row, col).
  void cellCenterPx(const PlaneGrid& grid, int row, int col, int* x, int* y) const;
};
GridImageLayout gridImageLayout(const PlaneGrid& grid, const RenderConfig& config);

/// BGR colour of each cell state in the state images.
void stateColour(CellState s, unsigned char bgr[3]);

/// Writes DIR/plane_NN_states.png and DIR/plane_NN_esdf.png for every plane.
Status renderPlaneImages(const Map& map, const std::string& dir, const RenderConfig& config,
                         std::vector<std::string>* written);

}  // namespace planemap::compiler
