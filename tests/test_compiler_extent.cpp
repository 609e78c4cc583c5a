// Any extent and density: a campus-sized cloud compiles at the default config (the voxel grid
// is tiled where one grid's 32-bit index would overflow), and a sparse scan's floor is Safe
// where it was scanned (the closing follows the gaps between its points).
#include <gtest/gtest.h>

#include <random>

#include "planemap/compiler/pipeline.hpp"

namespace planemap {
namespace {

double safeArea(const Plane& p) {
  std::size_t n = 0;
  for (std::uint8_t s : p.grid.states) n += s == static_cast<std::uint8_t>(CellState::kSafe) ? 1 : 0;
  return static_cast<double>(n) * p.grid.resolution_m * p.grid.resolution_m;
}

/// A level floor of sx by sy metres at `density` points per m^2 (uniform, 1 cm noise), and a
/// post of height `tall` in one corner that stretches the cloud's extent upwards.
compiler::PointCloud floorCloud(double sx, double sy, double density, double tall, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, sx), uy(0.0, sy), u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  compiler::PointCloud cloud;
  const auto n = static_cast<std::size_t>(sx * sy * density);
  for (std::size_t i = 0; i < n; ++i) cloud.points.emplace_back(ux(rng), uy(rng), noise(rng));
  for (int i = 0; i < 2000; ++i) cloud.points.emplace_back(0.3 * u01(rng), 0.3 * u01(rng), tall * u01(rng));
  return cloud;
}

TEST(CompilerExtent, CampusSizedSparseCloudCompilesAtDefaults) {
  // 150 x 130 x 25 m at 5 cm voxels is 3.9e9 voxels, past the 32-bit index of one voxel grid.
  const compiler::PointCloud cloud = floorCloud(150.0, 130.0, 3.0, 25.0, 1);
  compiler::CompileReport report;
  Map map;
  const Status s = compiler::compileCloud(cloud, compiler::CompilerConfig{}, &map, &report);
  ASSERT_TRUE(s.ok()) << s.toString();
  ASSERT_GE(map.planes.size(), 1u);
  double best = 0.0;
  for (const Plane& p : map.planes) best = std::max(best, safeArea(p));
  // 3 points per m^2 is 0.03 per cell: the fixed one-cell closing left 3.6 % Safe.
  EXPECT_GT(best, 0.9 * 150.0 * 130.0) << best;
}

TEST(CompilerExtent, SparseFloorIsSafeButADenseOneKeepsTheOneCellClosing) {
  for (const double density : {3.0, 10.0, 30.0}) {
    const compiler::PointCloud cloud = floorCloud(20.0, 15.0, density, 0.0, 2);
    compiler::CompileReport report;
    Map map;
    ASSERT_TRUE(compiler::compileCloud(cloud, compiler::CompilerConfig{}, &map, &report).ok());
    ASSERT_GE(map.planes.size(), 1u);
    EXPECT_GT(safeArea(map.planes[0]), 0.9 * 20.0 * 15.0) << density << " points/m^2";
  }
  // A dense floor: the closing stays one cell, so a 0.4 m hole in it (a post's footprint)
  // stays open.
  compiler::PointCloud cloud;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int i = 0; i < 40000; ++i) {
    const Eigen::Vector3f p(static_cast<float>(u(rng)), static_cast<float>(u(rng)), 0.0f);
    if ((p.head<2>() - Eigen::Vector2f(5.0f, 5.0f)).norm() > 0.2f) cloud.points.push_back(p);
  }
  compiler::CompileReport report;
  Map map;
  ASSERT_TRUE(compiler::compileCloud(cloud, compiler::CompilerConfig{}, &map, &report).ok());
  const Plane& p = map.planes[0];
  const Vec3 q = p.world_from_plane.inverse() * Vec3(5.0, 5.0, 0.0);
  int r, c;
  ASSERT_TRUE(p.grid.cellOf(q.head<2>(), &r, &c));
  EXPECT_NE(p.grid.state(r, c), CellState::kSafe);
}

}  // namespace
}  // namespace planemap
