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

}  // namespace planemap::testing
