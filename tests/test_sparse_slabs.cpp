// A sparse, noisy slab is one floor: a 10 x 8 m slab 0.2 m thick with a wall across it (a door
// in the middle), scanned at 30 points/m^2 with 2 cm of noise (the slab's top, underside and
// edges, the wall's faces), turned to several yaws. Region growing
// finds nothing on such a scan; the level-layer stage must give the slab's top as a floor with
// its height and area. Before the layers were peeled by height, the top and the underside
// joined through the runs on the slab's edge at some yaws (one group, 0.1 m RMS, refused) and
// the cloud compiled to nothing ("no traversable surface"): 3 of these 32 scans.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "planemap/compiler/pipeline.hpp"
#include "scene.hpp"

namespace planemap {
namespace {

std::string slabScene(double yaw_deg) {
  const double a = yaw_deg * M_PI / 180.0;
  auto p = [&](double x, double y) {
    std::ostringstream s;
    s.precision(9);
    s << "[" << std::cos(a) * x - std::sin(a) * y << ", " << std::sin(a) * x + std::cos(a) * y << "]";
    return s.str();
  };
  std::ostringstream s;
  s << "name: slab\ndescription: \"one slab\"\ndensity_per_m2: 30\nnoise_m: 0.02\nslabs:\n  - {name: floor, polygon: ["
    << p(0, 0) << ", " << p(10, 0) << ", " << p(10, 8) << ", " << p(0, 8) << "], z_m: 0.0, thickness_m: 0.2}\n"
    << "walls:\n  - {name: w0, from: " << p(0, 4) << ", to: " << p(4.44, 4) << ", z_m: 0.0, height_m: 2.5, thickness_m: 0.12}\n"
    << "  - {name: w1, from: " << p(5.36, 4) << ", to: " << p(10, 4) << ", z_m: 0.0, height_m: 2.5, thickness_m: 0.12}\n";
  return s.str();
}

TEST(SparseSlabs, ANoisySparseSlabIsOneFloorAtEveryYaw) {
  int compiled = 0, trials = 0;
  for (double yaw : {0.0, 17.0, 30.0, 45.0}) {
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      ++trials;
      scenes::Scene scene;
      ASSERT_TRUE(scenes::parseScene(slabScene(yaw), "slab", &scene).ok());
      scenes::SampleConfig sc;
      sc.density_per_m2 = scene.density_per_m2;
      sc.noise_m = scene.noise_m;
      sc.seed = seed;
      std::vector<Eigen::Vector3f> pts;
      ASSERT_TRUE(scenes::sampleScene(scene, sc, &pts).ok());
      compiler::PointCloud cloud;
      cloud.points.assign(pts.begin(), pts.end());
      Map map;
      compiler::CompileReport report;
      const Status s = compiler::compileCloud(cloud, compiler::CompilerConfig{}, &map, &report);
      EXPECT_TRUE(s.ok()) << "yaw " << yaw << " seed " << seed << ": " << s.message();
      if (!s.ok()) continue;
      ++compiled;
      // The top, level, at its height, with most of its 80 m^2 (less the wall's 1 m^2) Safe;
      // nothing else traversable.
      ASSERT_EQ(map.planes.size(), 1u) << "yaw " << yaw << " seed " << seed;
      const Plane& top = map.planes[0];
      EXPECT_LT(top.inclination_rad, 1.0 * M_PI / 180.0);
      EXPECT_NEAR(top.world_from_plane.translation().z(), 0.0, 0.03) << "yaw " << yaw << " seed " << seed;
      std::size_t safe = 0;
      for (std::uint8_t c : top.grid.states) safe += c == static_cast<std::uint8_t>(CellState::kSafe);
      const double area = static_cast<double>(safe) * top.grid.resolution_m * top.grid.resolution_m;
      EXPECT_GT(area, 0.8 * 80.0) << "yaw " << yaw << " seed " << seed;
      EXPECT_LT(area, 1.1 * 80.0) << "yaw " << yaw << " seed " << seed;
    }
  }
  EXPECT_EQ(compiled, trials);
}

}  // namespace
}  // namespace planemap
