#pragma once
// A built-in scene sampled and compiled once per test process (cached by name).
#include <string>

#include "planemap/common/map.hpp"
#include "scene.hpp"

namespace planemap::testing {

struct CompiledScene {
  scenes::Scene scene;
  Map map;
};

const CompiledScene& compiledScene(const std::string& name);
/// The same for a scene description of one's own, cached under `name`.
const CompiledScene& compiledSceneText(const std::string& name, const std::string& yaml_text);

}  // namespace planemap::testing
