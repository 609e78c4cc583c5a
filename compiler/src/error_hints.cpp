#include "error_hints.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

#include "planemap/common/parameter_hint.hpp"
#include "planemap/compiler/config_yaml.hpp"

namespace planemap::compiler {
namespace {

std::string fmtNum(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::string withConfigHint(const std::string& message) {
  std::vector<ParameterDefault> params;
  for (const ParameterInfo& p : compilerParameters()) params.push_back({p.key, p.default_value});
  return message + parameterHint(message, params, setFlag, "'planemapc config' lists every key");
}

std::string withCompileHint(const std::string& message, const CompilerConfig& config, const CompileReport& report) {
  auto starts = [&](const char* prefix) { return message.rfind(prefix, 0) == 0; };
  if (starts("no traversable surface found"))
    return message + "; for smaller planes try --set classify.min_plane_area_m2=" + fmtNum(config.classify.min_plane_area_m2 / 4) +
           ", for a tilted scan --up x,y,z";
  // Only where the filters took the points: a cloud that never had enough gains nothing.
  if (starts("preanalyse: fewer than") &&
      report.input_points - report.non_finite_dropped > static_cast<std::size_t>(std::max(10, config.preanalyse.graph_neighbours + 1)))
    return message + "; for a small or sparse cloud try --set preanalyse.voxel_size_m=" + fmtNum(config.preanalyse.voxel_size_m / 2);
  if (starts("rasterise:") && message.find("grid.resolution_m") != std::string::npos)
    return message + ", e.g. --set grid.resolution_m=" + fmtNum(config.grid.resolution_m * 2);
  if (starts("no traversable surface left after dropping ceilings"))
    return message + "; if floors were taken for ceilings try --set ceilings.below_ratio=" + fmtNum(config.ceilings.below_ratio * 3);
  return message;
}

}  // namespace planemap::compiler
