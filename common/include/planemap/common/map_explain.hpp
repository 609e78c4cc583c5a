#pragma once
// Why two places are not joined: which planes a point is on, which planes the plane graph
// reaches from each, and, between the two sides, the nearest pair of planes that touch but
// are not joined, with the reason (too steep, line blocked and where, robot does not fit,
// planes part, step too high, gap too wide). Used by `planemapc explain` and by the planner's
// no_valid_path message. Map only: no compiler or runtime code.
#include <set>
#include <string>
#include <vector>

#include "planemap/common/map.hpp"

namespace planemap {

/// The plane under a world point, and the point projected onto it.
struct PlaneLocation {
  int plane = -1;
  Vec2 plane_xy = Vec2::Zero();  ///< in the plane's frame [m]
  Vec3 world = Vec3::Zero();     ///< the projection [m]
  double height_m = 0.0;         ///< how far the point was above the plane [m]
};

/// The plane under `world`: inside its boundary and its grid, at most above_m above it or
/// below_m below it; of several, the one nearest below (a plane above counts double).
bool locatePlane(const Map& map, const Vec3& world, double above_m, double below_m, PlaneLocation* out);

/// The planes reachable from `plane` through the graph: from the vertices on its lines, along
/// edges, to the planes of the lines reached (the plane itself included).
std::set<int> reachablePlanes(const Map& map, int plane);

struct ExplainConfig {
  double safety_distance_m = 0.3;  ///< the clearance the robot keeps [m]
  double touch_m = 1.0;            ///< planes whose Safe cells come this close touch [m]
  double step_m = 0.08;            ///< touching planes this far apart in height meet at a step [m]
};

/// One pair of planes that touch but are not joined.
struct Disconnection {
  int plane_a = -1;       ///< on the start's side
  int plane_b = -1;       ///< on the goal's side (or beyond the start's side)
  int connection = -1;    ///< their line, -1 if they have none
  std::string reason;     ///< e.g. "too steep: plane 4 rises 38.2 deg"
  Vec3 where = Vec3::Zero();  ///< where they come closest, or the line's middle [m]
  double gap_m = 0.0;     ///< how far apart they come [m]
};

struct RouteExplanation {
  bool joined = false;           ///< the goal's plane is reachable from the start's
  std::set<int> start_side, goal_side;
  /// Pairs between the two sides, nearest first; if none touch, the start side's frontier
  /// (its lines and touching neighbours towards other planes).
  std::vector<Disconnection> pairs;
  /// One line: what stands between the two planes, or that they are joined.
  std::string summary;
};

RouteExplanation explainRoute(const Map& map, int start_plane, int goal_plane, const ExplainConfig& config = {});

}  // namespace planemap
