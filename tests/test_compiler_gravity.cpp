// The level stage: a cloud tilted off gravity and moved far from the origin compiles into the
// same map, in the cloud's own frame, with up recorded: no plane changes its kind, inclination
// or connections, and the graph joins the same planes.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "planemap/common/map_explain.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/compiler/stages.hpp"
#include "scene.hpp"

namespace planemap {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::vector<Eigen::Vector3f> sceneCloud(const std::string& name) {
  std::string text;
  scenes::Scene scene;
  EXPECT_TRUE(scenes::builtinSceneText(name, &text));
  EXPECT_TRUE(scenes::parseScene(text, name, &scene).ok());
  scenes::SampleConfig sc;
  sc.density_per_m2 = 400;
  sc.noise_m = scene.noise_m;
  std::vector<Eigen::Vector3f> pts;
  EXPECT_TRUE(scenes::sampleScene(scene, sc, &pts).ok());
  return pts;
}

Map compile(const std::vector<Eigen::Vector3f>& pts, const compiler::CompilerConfig& config) {
  compiler::PointCloud cloud;
  cloud.points.assign(pts.begin(), pts.end());
  compiler::CompileReport report;
  Map map;
  const Status s = compiler::compileCloud(cloud, config, &map, &report);
  EXPECT_TRUE(s.ok()) << s.toString();
  return map;
}

/// The graph's joined plane pairs, each plane named by its index in `order`.
std::set<std::pair<int, int>> joinedPairs(const Map& map, const std::vector<int>& order) {
  std::set<std::pair<int, int>> out;
  for (const GraphVertex& v : map.vertices) {
    const Connection& c = map.connections[static_cast<std::size_t>(v.connection)];
    const int a = order[static_cast<std::size_t>(c.plane_a)], b = order[static_cast<std::size_t>(c.plane_b)];
    out.insert({std::min(a, b), std::max(a, b)});
  }
  return out;
}

void expectSameMap(const Map& level, const Map& tilted, const Isometry3& T) {
  ASSERT_EQ(level.planes.size(), tilted.planes.size());
  // Each level plane's twin: the tilted plane whose frame is T times its frame.
  std::vector<int> twin(level.planes.size(), -1);
  for (std::size_t i = 0; i < level.planes.size(); ++i) {
    const Isometry3 expected = T * level.planes[i].world_from_plane;
    double best = 1e9;
    for (std::size_t j = 0; j < tilted.planes.size(); ++j) {
      const double d = (tilted.planes[j].world_from_plane.translation() - expected.translation()).norm();
      if (d < best) best = d, twin[i] = static_cast<int>(j);
    }
    ASSERT_LT(best, 0.1) << "plane " << i << " has no twin";
    const Plane& a = level.planes[i];
    const Plane& b = tilted.planes[static_cast<std::size_t>(twin[i])];
    EXPECT_EQ(a.kind, b.kind) << "plane " << i;
    // Voxels fall differently in a tilted cloud: fits agree to a few tenths of a degree.
    EXPECT_NEAR(a.inclination_rad, b.inclination_rad, 0.5 * kDeg) << "plane " << i;
    const double angle = std::acos(std::min(1.0, (T.linear() * a.normal()).dot(b.normal()))) / kDeg;
    EXPECT_LT(angle, 0.5) << "plane " << i << " (" << toString(a.kind) << ")";
  }
  std::vector<int> identity(level.planes.size());
  for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<int>(i);
  std::vector<int> back(tilted.planes.size(), -1);
  for (std::size_t i = 0; i < twin.size(); ++i) back[static_cast<std::size_t>(twin[i])] = static_cast<int>(i);
  EXPECT_EQ(joinedPairs(level, identity), joinedPairs(tilted, back));
}

class Gravity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::vector<Eigen::Vector3f> pts = sceneCloud("building");
    T_.linear() = Eigen::AngleAxisd(3.0 * kDeg, Vec3(std::cos(0.5), std::sin(0.5), 0.0)).toRotationMatrix();
    T_.translation() = Vec3(1234.5, -2345.25, 80.0);
    tilted_pts_.reserve(pts.size());
    for (const Eigen::Vector3f& p : pts) tilted_pts_.push_back((T_ * p.cast<double>()).cast<float>());
    level_ = compile(pts, compiler::CompilerConfig{});
  }
  static Isometry3 T_;
  static std::vector<Eigen::Vector3f> tilted_pts_;
  static Map level_;
};
Isometry3 Gravity::T_ = Isometry3::Identity();
std::vector<Eigen::Vector3f> Gravity::tilted_pts_;
Map Gravity::level_;

TEST_F(Gravity, TiltedFarCloudEstimatesUpAndGivesTheSameMap) {
  const Map tilted = compile(tilted_pts_, compiler::CompilerConfig{});
  const Vec3 up = T_.linear().col(2);
  EXPECT_LT(std::acos(std::min(1.0, tilted.meta.up.dot(up))) / kDeg, 0.05) << tilted.meta.up.transpose();
  EXPECT_EQ(level_.meta.up, Vec3::UnitZ());
  expectSameMap(level_, tilted, T_);
  // The top floor is reached from the ground in both.
  EXPECT_EQ(reachablePlanes(level_, 0).size(), reachablePlanes(tilted, 0).size());
}

TEST_F(Gravity, GivenUpIsUsed) {
  compiler::CompilerConfig config;
  const Vec3 up = T_.linear().col(2);
  char text[96];
  std::snprintf(text, sizeof text, "%.12f,%.12f,%.12f", up.x(), up.y(), up.z());
  config.gravity.up = text;
  const Map tilted = compile(tilted_pts_, config);
  EXPECT_LT((tilted.meta.up - up).norm(), 1e-9);
  expectSameMap(level_, tilted, T_);
}

TEST(GravityConfig, RefusesMalformedOrImplausibleUp) {
  compiler::GravityConfig g;
  for (const char* bad : {"up", "0,0", "0,0,1,2", "0;0;1", "0,0,0", "1,0,0.1", "nan,0,1"}) {
    g.up = bad;
    EXPECT_FALSE(compiler::checkGravityConfig(g).ok()) << bad;
  }
  for (const char* good : {"auto", "0,0,1", "0.05,-0.02,1"}) {
    g.up = good;
    EXPECT_TRUE(compiler::checkGravityConfig(g).ok()) << good;
  }
}

}  // namespace
}  // namespace planemap
