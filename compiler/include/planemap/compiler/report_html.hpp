#pragma once
// `planemapc report`: one self-contained HTML file (three.js inlined, nothing fetched at view
// time) with the 3D scene and a toggle per layer (cloud sample, planes, ESDF, graph,
// trajectory), the speed profile, the inspect summary and the per-stage timings.
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/compiler/trajectory_file.hpp"

namespace planemap::compiler {

struct ReportInputs {
  const Map* map = nullptr;
  std::string title;                      ///< e.g. the map file's name
  std::string inspect_json;               ///< `planemapc inspect --json` of the map
  std::string build_stats_json;           ///< `planemapc build --stats` output, or empty
  const TrajectoryFile* trajectory = nullptr;
  std::vector<Eigen::Vector3f> cloud_sample;  ///< points of the input cloud to show (already subsampled)
  std::string threejs_dir;                ///< folder with three.min.js and OrbitControls.js
};

/// Where three.js was put at build time (or $PLANEMAP_THREEJS_DIR, or the installed copy);
/// empty if it is nowhere.
std::string findThreejsDir();

/// Writes the report atomically.
Status writeReportHtml(const ReportInputs& inputs, const std::string& path);

}  // namespace planemap::compiler
