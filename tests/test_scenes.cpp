// The scene generator against its own geometry: determinism, density, ground truth that is
// consistent (connection lines lie on both planes, the stair plane is the least-squares plane
// of its treads and risers) and refusals of bad scene descriptions.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "planemap/common/geometry.hpp"
#include "scene.hpp"

namespace planemap::scenes {
namespace {

Scene builtin(const std::string& name) {
  std::string text;
  EXPECT_TRUE(builtinSceneText(name, &text)) << name;
  Scene s;
  const Status st = parseScene(text, name, &s);
  EXPECT_TRUE(st.ok()) << st.toString();
  return s;
}

double distanceToPlane(const TruthPlane& p, const Vec3& x) { return std::abs(p.normal.dot(x) - p.offset_m); }

/// Inside the plane's outline, seen along its normal.
bool insideOutline(const TruthPlane& p, const Vec3& x, double margin) {
  const Isometry3 T = makePlaneFrame(p.normal, Vec3::UnitX(), p.polygon[0]);
  Vec2List poly;
  for (const Vec3& v : p.polygon) poly.push_back((T.inverse() * v).head<2>());
  const Vec2 q = (T.inverse() * x).head<2>();
  if (pointInPolygon(poly, q)) return true;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    if (distanceToSegment(q, poly[i], poly[(i + 1) % poly.size()]) < margin) return true;
  }
  return false;
}

TEST(Scenes, AllBuiltinsParseAndHaveTruthAndQueries) {
  const auto names = builtinSceneNames();
  EXPECT_GE(names.size(), 5u);
  for (const char* n : {"planes", "platform", "multilayer", "building", "spiral_stairs"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  for (const std::string& name : names) {
    const Scene s = builtin(name);
    GroundTruth t;
    const Status st = computeGroundTruth(s, &t);
    ASSERT_TRUE(st.ok()) << st.toString();
    EXPECT_GE(t.planes.size(), 2u) << name;
    EXPECT_GE(t.connections.size(), 1u) << name;
    EXPECT_GE(s.queries.size(), 1u) << name;
    for (const TruthPlane& p : t.planes) {
      EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
      EXPECT_GT(p.normal.z(), 0.0);
      EXPECT_GT(p.area_m2, 1.0) << name << "/" << p.name;
      for (const Vec3& v : p.polygon) EXPECT_LT(distanceToPlane(p, v), 1e-9) << p.name;
      if (p.kind != "floor") {
        EXPECT_NEAR(p.ascent.dot(p.normal), 0.0, 1e-12);
      }
    }
    // Every connection line lies on both of its planes and within both outlines.
    for (const TruthConnection& c : t.connections) {
      const TruthPlane& a = t.planes[static_cast<std::size_t>(c.plane_a)];
      const TruthPlane& b = t.planes[static_cast<std::size_t>(c.plane_b)];
      for (const Vec3& e : {Vec3(c.endpoint0), Vec3(c.endpoint1)}) {
        EXPECT_LT(distanceToPlane(a, e), 1e-3) << name << ": " << a.name << "-" << b.name;
        EXPECT_LT(distanceToPlane(b, e), 1e-3) << name << ": " << a.name << "-" << b.name;
        EXPECT_TRUE(insideOutline(a, e, 0.05)) << name << ": endpoint off " << a.name;
      }
    }
    // Every query starts and ends on some traversable plane.
    for (const QuerySpec& q : s.queries) {
      for (const Eigen::Vector4d& pose : {Eigen::Vector4d(q.start), Eigen::Vector4d(q.goal)}) {
        bool on = false;
        for (const TruthPlane& p : t.planes) on |= distanceToPlane(p, pose.head<3>()) < 0.02 && insideOutline(p, pose.head<3>(), 0.0);
        EXPECT_TRUE(on) << name << "/" << q.name << ": pose off every plane";
      }
    }
  }
}

TEST(Scenes, SameSeedSameCloudOtherSeedOtherCloud) {
  const Scene s = builtin("planes");
  SampleConfig cfg;
  cfg.density_per_m2 = 20;
  std::vector<Eigen::Vector3f> a, b, c;
  ASSERT_TRUE(sampleScene(s, cfg, &a).ok());
  ASSERT_TRUE(sampleScene(s, cfg, &b).ok());
  cfg.seed = 2;
  ASSERT_TRUE(sampleScene(s, cfg, &c).ok());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
  EXPECT_FALSE(a.size() == c.size() && std::equal(a.begin(), a.end(), c.begin()));
}

TEST(Scenes, FloorsAreSampledAtTheRequestedDensity) {
  const Scene s = builtin("platform");
  GroundTruth t;
  ASSERT_TRUE(computeGroundTruth(s, &t).ok());
  SampleConfig cfg;
  cfg.density_per_m2 = 50;
  cfg.noise_m = 0.0;
  std::vector<Eigen::Vector3f> pts;
  ASSERT_TRUE(sampleScene(s, cfg, &pts).ok());
  for (const TruthPlane& p : t.planes) {
    if (p.kind != "floor") continue;
    std::size_t on = 0;
    for (const auto& f : pts) {
      const Vec3 x = f.cast<double>();
      on += distanceToPlane(p, x) < 1e-4 && insideOutline(p, x, 0.0) ? 1 : 0;
    }
    // Its traversable area (outline minus what stands on it) at 50 points/m^2.
    EXPECT_NEAR(static_cast<double>(on), p.area_m2 * cfg.density_per_m2, 0.1 * p.area_m2 * cfg.density_per_m2) << p.name;
  }
}

TEST(Scenes, StairPlaneIsTheLeastSquaresPlaneOfItsSteps) {
  const Scene s = builtin("multilayer");
  GroundTruth t;
  ASSERT_TRUE(computeGroundTruth(s, &t).ok());
  SampleConfig cfg;
  cfg.density_per_m2 = 400;
  cfg.noise_m = 0.0;
  std::vector<Eigen::Vector3f> pts;
  ASSERT_TRUE(sampleScene(s, cfg, &pts).ok());
  for (const StairSpec& st : s.stairs) {
    const auto it = std::find_if(t.planes.begin(), t.planes.end(), [&](const TruthPlane& p) { return p.name == st.name; });
    ASSERT_NE(it, t.planes.end());
    const Vec3 d(std::cos(st.yaw_deg * M_PI / 180), std::sin(st.yaw_deg * M_PI / 180), 0);
    const Vec3 l = Vec3::UnitZ().cross(d);
    // Tread and riser points of this flight: inside its footprint, above its foot, not the sides.
    std::vector<Vec3> steps;
    for (const auto& f : pts) {
      const Vec3 r = f.cast<double>() - st.start;
      const double dd = r.dot(d), ll = r.dot(l);
      if (dd > -0.01 && dd < (st.steps - 1) * st.run_m + 0.01 && std::abs(ll) < st.width_m / 2 - 0.01 && r.z() > 0.001 &&
          r.z() < st.steps * st.rise_m + 0.001) {
        steps.push_back(f.cast<double>());
      }
    }
    ASSERT_GT(steps.size(), 1000u);
    Vec3 mean = Vec3::Zero();
    for (const Vec3& p : steps) mean += p;
    mean /= static_cast<double>(steps.size());
    Mat3 cov = Mat3::Zero();
    for (const Vec3& p : steps) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
    Vec3 n = eig.eigenvectors().col(0);
    if (n.z() < 0) n = -n;
    EXPECT_LT(std::acos(std::min(1.0, n.dot(it->normal))) * 180 / M_PI, 1.0) << st.name;
    EXPECT_LT(distanceToPlane(*it, mean), 0.01) << st.name;  // the centroid lies on the truth plane
  }
}

TEST(Scenes, RefusesBadDescriptions) {
  Scene s;
  EXPECT_EQ(parseScene("name: x\nslabs: []\n", "t", &s).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parseScene("name: x\ncolour: red\nslabs: [{name: a, polygon: [[0,0],[1,0],[0,1]], z_m: 0}]\n", "t", &s).code(),
            StatusCode::kInvalidArgument);
  const Status neg = parseScene("name: x\ndensity_per_m2: -3\nslabs: [{name: a, polygon: [[0,0],[1,0],[0,1]], z_m: 0}]\n", "t", &s);
  EXPECT_EQ(neg.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(neg.message().find("density_per_m2"), std::string::npos) << neg.message();
  EXPECT_EQ(parseScene("name: [unclosed\n", "t", &s).code(), StatusCode::kBadFormat);
  // A ramp whose top edge rests on nothing is refused when the truth is derived.
  ASSERT_TRUE(parseScene("name: x\nslabs: [{name: a, polygon: [[0,0],[10,0],[10,10],[0,10]], z_m: 0}]\n"
                         "ramps: [{name: r, start: [2, 5, 0], yaw_deg: 0, run_m: 5, rise_m: 1}]\n", "t", &s).ok());
  GroundTruth t;
  const Status nowhere = computeGroundTruth(s, &t);
  EXPECT_EQ(nowhere.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(nowhere.message().find("ramp 'r' top"), std::string::npos) << nowhere.message();
  SampleConfig cfg;
  cfg.density_per_m2 = -1;
  std::vector<Eigen::Vector3f> pts;
  EXPECT_EQ(sampleScene(s, cfg, &pts).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace planemap::scenes
