#pragma once
// The one YAML adapter for CompilerConfig: reads a YAML file or text, applies --set
// key=value overrides, validates every value against its documented range, and writes the
// full config back as YAML (stored in every map).
#include <string>
#include <vector>

#include "planemap/common/status.hpp"
#include "planemap/compiler/config.hpp"

namespace planemap::compiler {

/// One documented parameter: dotted key, unit, allowed range and what it does.
struct ParameterInfo {
  std::string key;          ///< e.g. "preanalyse.voxel_size_m"
  std::string type;         ///< "float", "int" or "string"
  std::string default_value;
  double min = 0.0, max = 0.0;  ///< inclusive range for numbers
  std::string help;
};

/// Every parameter of CompilerConfig, in a fixed order, with the defaults of CompilerConfig{}.
std::vector<ParameterInfo> compilerParameters();

/// Applies YAML text (nested maps: `preanalyse: {voxel_size_m: 0.05}`) onto config.
/// Unknown keys and out-of-range values are refused, naming the key.
Status applyConfigYaml(const std::string& yaml_text, const std::string& source, CompilerConfig* config);

/// Applies one "key=value" override, e.g. "grid.resolution_m=0.05".
Status applyConfigOverride(const std::string& assignment, CompilerConfig* config);

/// Checks every value against its range.
Status validateConfig(const CompilerConfig& config);

/// The full config as YAML.
std::string configToYaml(const CompilerConfig& config);

}  // namespace planemap::compiler
