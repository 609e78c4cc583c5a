#pragma once
// What changed between two maps of one building (a rescan, a new compiler): planes added,
// removed or changed, connections added, removed or changed in their outcome, and which
// storeys reach which. Used by `planemapc diff`, so that a CI job fails with a readable reason
// when a rescan disconnects a floor. Map only: no compiler or runtime code.
#include <string>
#include <vector>

#include "planemap/common/map.hpp"

namespace planemap {

struct DiffConfig {
  double max_normal_deg = 5.0;      ///< two planes are the same if their normals agree this closely ...
  double max_offset_m = 0.15;       ///< ... their planes lie this close at each other's centre ...
  double min_overlap = 0.3;         ///< ... and this fraction of the smaller one's Safe cells lies on the other's Safe cells
  double changed_area = 0.1;        ///< a matched plane whose Safe area changed by more than this fraction has changed
  double changed_normal_deg = 1.0;  ///< ... or whose normal turned by more than this [deg]
  double storey_min_area_m2 = 20.0; ///< a floor of at least this Safe area is a storey
};

/// A plane of one map or both: its index in each (-1 where it is missing).
struct PlaneChange {
  int old_plane = -1, new_plane = -1;
  PlaneKind kind = PlaneKind::kFloor;
  double old_area_m2 = 0.0, new_area_m2 = 0.0;  ///< Safe area
  double normal_change_deg = 0.0;
  double height_m = 0.0;  ///< world z of the plane's centre (the old one's where it exists) [m]
};

struct ConnectionChange {
  int old_connection = -1, new_connection = -1;
  int old_a = -1, old_b = -1, new_a = -1, new_b = -1;  ///< the planes it joins, in each map
  JoinStatus old_status = JoinStatus::kJoined, new_status = JoinStatus::kJoined;
};

/// Two storeys (each a floor of the old map) and whether each map joins them.
struct StoreyReach {
  int old_a = -1, old_b = -1;  ///< planes of the old map
  int new_a = -1, new_b = -1;  ///< their matches in the new map (-1: gone)
  double height_a_m = 0.0, height_b_m = 0.0;
  bool old_joined = false, new_joined = false;
};

struct MapDiff {
  std::vector<PlaneChange> planes_removed, planes_added, planes_changed;
  int planes_same = 0;
  std::vector<ConnectionChange> connections_removed, connections_added, connections_changed;
  int connections_same = 0;
  std::vector<StoreyReach> storeys;  ///< every pair of the old map's storeys
  /// Pairs of storeys the old map joined and the new one does not.
  int reach_lost() const;
  int reach_gained() const;
  bool any_change() const;
};

MapDiff diffMaps(const Map& old_map, const Map& new_map, const DiffConfig& config = {});

/// A storey: a floor of at least DiffConfig::storey_min_area_m2 Safe.
struct Storey {
  int plane = -1;             ///< index in map.planes
  double height_m = 0.0;      ///< its centre along the map's up [m]
  double safe_area_m2 = 0.0;  ///< its Safe area [m^2]
};

/// The map's storeys, lowest first along the map's up (ties by plane index): storey k of
/// `planemapc batch`'s checks is the k-th, and diffMaps pairs the old map's.
std::vector<Storey> mapStoreys(const Map& map, double min_area_m2 = DiffConfig{}.storey_min_area_m2);

/// The diff as text, one line per change, most important first (reachability lost), then a
/// summary line.
std::string diffText(const MapDiff& diff);

}  // namespace planemap
