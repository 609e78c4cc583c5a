#pragma once
// Stair flights as chains of treads (stage 3b, stair_flights.cpp): level patches of the points
// region growing left over, chained step by step and fitted through the treads' centres.
#include <vector>

#include "planemap/compiler/cloud.hpp"
#include "planemap/compiler/config.hpp"

namespace planemap::compiler::detail {

/// A tread: level points of one step; `segment` is its traversable segment, or -1 for a level
/// patch of unsegmented points.
struct Tread {
  std::vector<int> indices;
  double z = 0.0;
  int segment = -1;
};

/// Level patches among the points: those whose normals lie within tread_normal_deg of
/// vertical, split per column (0.1 m, wider on sparse clouds) into height levels and joined
/// across neighbouring columns whose levels lie within tread_height_tol_m. Patches that are
/// level and no deeper than `max_depth_m` are returned, ordered by their first point. A patch
/// up to twice that deep is split once more with half the tolerance, and its main part
/// returned if the rest was a fringe of another level (noise joins a tread to a level a small
/// step from it).
std::vector<Tread> levelPatches(const AnalysedCloud& cloud, const std::vector<int>& points, const StairConfig& config,
                                double spacing_m, double max_depth_m);

/// Flights as chains of treads: treads within max_tread_gap_m of each other horizontally whose
/// heights differ by a riser join one chain; a chain of at least min_treads distinct heights
/// whose points fit an inclined plane like a sawtooth is a flight, its inclination fitted
/// through the treads' centres. Its median step holds min_median_tread_points, or what
/// min_step_area_m2 holds at `spacing_m` if fewer. The segments of the treads used are marked.
std::vector<PlaneCandidate> flightsFromTreads(const AnalysedCloud& cloud, const StairConfig& config, double spacing_m,
                                              const std::vector<Tread>& treads, std::vector<bool>* used_segment);

}  // namespace planemap::compiler::detail
