// planemapc on every synthetic scene against the scene's ground truth (issue 3's criteria).
#include <gtest/gtest.h>

#include <cstdio>

#include "planemap/compiler/pipeline.hpp"
#include "scene_truth.hpp"

namespace planemap {
namespace {

struct Compiled {
  scenes::Scene scene;
  scenes::GroundTruth truth;
  Map map;
};

Compiled compileScene(const std::string& name, double density, std::uint64_t seed = 1) {
  Compiled c;
  std::string text;
  EXPECT_TRUE(scenes::builtinSceneText(name, &text));
  EXPECT_TRUE(scenes::parseScene(text, name, &c.scene).ok());
  EXPECT_TRUE(scenes::computeGroundTruth(c.scene, &c.truth).ok());
  scenes::SampleConfig sc;
  sc.density_per_m2 = density;
  sc.noise_m = c.scene.noise_m;
  sc.seed = seed;
  std::vector<Eigen::Vector3f> pts;
  EXPECT_TRUE(scenes::sampleScene(c.scene, sc, &pts).ok());
  compiler::PointCloud cloud;
  cloud.points.assign(pts.begin(), pts.end());
  compiler::CompileReport report;
  const Status s = compiler::compileCloud(cloud, compiler::CompilerConfig{}, &c.map, &report);
  EXPECT_TRUE(s.ok()) << s.toString();
  return c;
}

class CompilerScene : public ::testing::TestWithParam<const char*> {};

TEST_P(CompilerScene, MatchesGroundTruth) {
  const Compiled c = compileScene(GetParam(), 400);
  const testing::TruthComparison cmp = testing::compareToTruth(c.scene, c.truth, c.map);
  std::printf("%s", cmp.report.c_str());
  for (const std::string& f : cmp.failures) ADD_FAILURE() << f;
}

INSTANTIATE_TEST_SUITE_P(AllScenes, CompilerScene,
                         ::testing::Values("planes", "platform", "multilayer", "building", "spiral_stairs"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

}  // namespace
}  // namespace planemap
