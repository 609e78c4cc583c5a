#pragma once
// The searched grid path of one plane part made drivable, for the optimiser's starting point:
// pulled tight where that keeps its clearance, its corners rounded by arcs that keep it too,
// sampled with heading and curvature.
#include <vector>

#include "planemap/common/map.hpp"

namespace planemap::runtime {

struct PathSample {
  Vec2 xy = Vec2::Zero();  ///< plane frame [m]
  double s = 0.0;          ///< arc length from the path's start [m]
  double heading = 0.0;    ///< direction of travel in the plane frame [rad], continuous (unwrapped)
  double curvature = 0.0;  ///< d heading / ds [1/m]; an in-place turn (a sharp corner) is a heading jump at one s
  bool piece_start = false;  ///< a straight piece or an arc begins here (or the path ends)
};

struct DrivablePathConfig {
  double clearance_m = 0.43;     ///< keep at least this ESDF where the grid path had it (and never less than it had) [m]
  double max_radius_m = 1.0;     ///< corners are rounded by arcs of at most this radius [m]
  double min_radius_m = 0.05;    ///< below this a corner stays sharp (a turn in place) [m]
  double sample_step_m = 0.1;    ///< spacing of the samples along the path [m]
};

/// From a polyline (the grid path with its end points, plane frame): the shortcuts from vertex to
/// vertex whose ESDF along them stays at least min(clearance_m, the least ESDF of the polyline
/// between them), then each corner rounded by the largest arc (≤ max_radius_m, within half of
/// each adjacent edge, all of an edge to an end) that keeps the clearance of the corner. The first
/// and last points are kept, and so are the points `fixed` marks (no shortcut passes them; their
/// corners are rounded too). One sample when the polyline has one distinct point.
std::vector<PathSample> drivablePath(const PlaneGrid& grid, const Vec2List& polyline, const DrivablePathConfig& config,
                                     const std::vector<bool>& fixed = {});

/// The sample at arc length s, linearly between samples (heading and curvature of the nearer).
PathSample sampleAt(const std::vector<PathSample>& path, double s);

}  // namespace planemap::runtime
