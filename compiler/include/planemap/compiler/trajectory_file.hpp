#pragma once
// Trajectories written by planemap-plan (-o traj.csv | traj.json), read back for pictures,
// exports and the report. Checked against the map they belong to.
#include <string>
#include <utility>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"

namespace planemap::compiler {

struct TrajectorySample {
  double t = 0.0;
  int plane = 0;
  Vec3 position = Vec3::Zero();
  double yaw = 0.0, v = 0.0, omega = 0.0;
  double v_limit = -1.0, omega_limit = -1.0;  ///< limits in force; negative when the file has none
};

struct TrajectoryFile {
  std::vector<TrajectorySample> samples;
  Vec3List search_path;  ///< the searched grid path (JSON files only)
  std::vector<std::pair<std::string, std::string>> plan_info;  ///< the planner's summary (JSON files only)
};

/// Reads a CSV (header row with at least t,plane,x,y,z,yaw,v,omega) or JSON (`samples` array)
/// trajectory. Refuses, naming the file and the line or sample: a missing column, a
/// non-number, a non-finite value, time going backwards, a plane index the map does not
/// have, fewer than two samples.
Status readTrajectoryFile(const std::string& path, const Map& map, TrajectoryFile* out);

}  // namespace planemap::compiler
