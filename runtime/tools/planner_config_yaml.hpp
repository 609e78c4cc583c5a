#pragma once
// The YAML adapter of PlannerConfig, used by planemap-plan (the runtime library itself takes
// plain structs and needs no YAML parser). One table binds every dotted key to its field,
// range and help; the file loader, --set overrides and docs/parameters-runtime.md all read it.
#include <string>
#include <vector>

#include "planemap/common/status.hpp"
#include "planemap/runtime/planner_config.hpp"

namespace planemap::runtime {

struct PlannerParameter {
  std::string key, type, default_value, help;
  double min = 0.0, max = 0.0;
};

std::vector<PlannerParameter> plannerParameters();
Status applyPlannerYaml(const std::string& yaml_text, const std::string& source, PlannerConfig* config);
Status applyPlannerOverride(const std::string& assignment, PlannerConfig* config);
std::string plannerConfigToYaml(const PlannerConfig& config);
/// The parameter table of docs/parameters-runtime.md.
std::string plannerParametersMarkdown();

}  // namespace planemap::runtime
