#include "compiled_scene.hpp"

#include <gtest/gtest.h>

#include <map>

#include "planemap/compiler/pipeline.hpp"

namespace planemap::testing {

namespace {
std::map<std::string, CompiledScene>& cache() {
  static std::map<std::string, CompiledScene> c;
  return c;
}
}  // namespace

const CompiledScene& compiledScene(const std::string& name) {
  auto it = cache().find(name);
  if (it != cache().end()) return it->second;
  std::string text;
  EXPECT_TRUE(scenes::builtinSceneText(name, &text));
  return compiledSceneText(name, text);
}

const CompiledScene& compiledSceneText(const std::string& name, const std::string& text) {
  auto it = cache().find(name);
  if (it != cache().end()) return it->second;
  CompiledScene c;
  EXPECT_TRUE(scenes::parseScene(text, name, &c.scene).ok());
  scenes::SampleConfig sc;
  sc.density_per_m2 = 400;
  sc.noise_m = c.scene.noise_m;
  std::vector<Eigen::Vector3f> pts;
  EXPECT_TRUE(scenes::sampleScene(c.scene, sc, &pts).ok());
  compiler::PointCloud cloud;
  cloud.points.assign(pts.begin(), pts.end());
  compiler::CompileReport report;
  EXPECT_TRUE(compiler::compileCloud(cloud, compiler::CompilerConfig{}, &c.map, &report).ok());
  return cache().emplace(name, std::move(c)).first->second;
}

}  // namespace planemap::testing
