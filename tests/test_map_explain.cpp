// Why two places are not joined (common/map_explain): the platform scene compiled for a robot
// that takes neither its 12 deg ramp nor its 28 deg stair must be explained as "too steep" at
// one of those two planes, by explainRoute and by the planner's no_valid_path message; the
// default robot's map is joined. Oracle: the scene's ground truth (which plane is a ramp or a
// stair, where the floors are).
#include <gtest/gtest.h>

#include "compiled_scene.hpp"
#include "planemap/common/map_explain.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/runtime/planner.hpp"

namespace planemap {
namespace {

using testing::compiledScene;

Map compilePlatform(const compiler::CompilerConfig& config) {
  std::string text;
  EXPECT_TRUE(scenes::builtinSceneText("platform", &text));
  scenes::Scene scene;
  EXPECT_TRUE(scenes::parseScene(text, "platform", &scene).ok());
  scenes::SampleConfig sc;
  sc.density_per_m2 = 400;
  sc.noise_m = scene.noise_m;
  std::vector<Eigen::Vector3f> pts;
  EXPECT_TRUE(scenes::sampleScene(scene, sc, &pts).ok());
  compiler::PointCloud cloud;
  cloud.points.assign(pts.begin(), pts.end());
  Map map;
  compiler::CompileReport report;
  EXPECT_TRUE(compiler::compileCloud(cloud, config, &map, &report).ok());
  return map;
}

int planeAt(const Map& map, const Vec3& p) {
  PlaneLocation l;
  return locatePlane(map, p, 0.5, 0.2, &l) ? l.plane : -1;
}

const Vec3 kGround(2, 5, 0), kPlatform(14, 4, 1.6);

TEST(MapExplain, TheDefaultRobotsMapIsJoined) {
  const Map& map = compiledScene("platform").map;
  const int a = planeAt(map, kGround), b = planeAt(map, kPlatform);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_NE(a, b);
  const RouteExplanation e = explainRoute(map, a, b);
  EXPECT_TRUE(e.joined) << e.summary;
  EXPECT_TRUE(e.goal_side.count(a)) << e.summary;
  EXPECT_NE(e.summary.find("are joined"), std::string::npos) << e.summary;
}

TEST(MapExplain, ARobotThatClimbsTenDegreesIsToldTheWayUpIsTooSteep) {
  compiler::CompilerConfig config;
  config.robot.max_slope_deg = 10.0;
  const Map map = compilePlatform(config);
  const int a = planeAt(map, kGround), b = planeAt(map, kPlatform);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  const RouteExplanation e = explainRoute(map, a, b);
  EXPECT_FALSE(e.joined);
  EXPECT_FALSE(e.start_side.count(b));
  ASSERT_FALSE(e.pairs.empty()) << e.summary;
  EXPECT_NE(e.summary.find("too steep"), std::string::npos) << e.summary;
  // The steep plane named is the ramp or the stair, on the start's side or the goal's.
  const Disconnection& d = e.pairs.front();
  const auto steep = [&](int p) { return p >= 0 && map.planes[static_cast<std::size_t>(p)].kind != PlaneKind::kFloor; };
  EXPECT_TRUE(steep(d.plane_a) || steep(d.plane_b)) << e.summary;
  EXPECT_GE(d.connection, 0) << "the two planes share a line: " << e.summary;
  // Where is on or near the route between ground and platform (the ramp spans x 4.5-12, the
  // stair x 18-20.7), not somewhere else in the hall.
  EXPECT_GT(d.where.x(), 3.5);
  EXPECT_LT(d.where.x(), 21.7);
  EXPECT_LT(d.where.z(), 2.0);

  // The planner says the same instead of a bare "no path".
  runtime::Planner planner(map);
  runtime::Query q;
  q.start.position = kGround;
  q.goal.position = kPlatform;
  const runtime::PlanResult r = planner.plan(q);
  EXPECT_EQ(r.status, runtime::PlanStatus::kNoValidPath) << r.message;
  EXPECT_NE(r.message.find("too steep"), std::string::npos) << r.message;
}

TEST(MapExplain, EveryNamedQueryOfTheBuiltInScenesIsReachable) {
  for (const char* scene : {"platform", "multilayer"}) {
    const auto& c = compiledScene(scene);
    for (const auto& q : c.scene.queries) {
      const int a = planeAt(c.map, q.start.head<3>()), b = planeAt(c.map, q.goal.head<3>());
      ASSERT_GE(a, 0) << q.name;
      ASSERT_GE(b, 0) << q.name;
      EXPECT_EQ(reachablePlanes(c.map, a).count(b), 1u) << q.name;
      EXPECT_TRUE(explainRoute(c.map, a, b).joined) << q.name;
    }
  }
}

}  // namespace
}  // namespace planemap
