#include "ms_fixture.hpp"

#include <cmath>

#include "planemap/common/geometry.hpp"

namespace planemap::testing {

PlaneGrid linearGrid(double a, double bx, double by) {
  PlaneGrid g;
  g.origin_m = Vec2(-5, -5);
  g.resolution_m = 0.1;
  g.rows = g.cols = 100;
  g.states.assign(g.size(), static_cast<std::uint8_t>(CellState::kSafe));
  g.esdf_m.resize(g.size());
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Vec2 p = g.cellCenter(r, c);
      g.esdf_m[g.index(r, c)] = static_cast<float>(a + bx * p.x() + by * p.y());
    }
  return g;
}

Map twoPlaneMap() {
  Map map;
  Plane floor;
  floor.id = 0;
  floor.world_from_plane = makePlaneFrame(Vec3::UnitZ(), Vec3(1, 1, 0), Vec3(0, 0, 0));
  floor.grid = linearGrid(1.0, 0.05, -0.03);
  Plane stair;
  stair.id = 1;
  stair.kind = PlaneKind::kStair;
  const double a = 15.0 * M_PI / 180.0;
  stair.inclination_rad = a;
  const Vec3 n(-std::sin(a), 0, std::cos(a));
  stair.world_from_plane = makePlaneFrame(n, ascentDirection(n), Vec3(3, 0, std::tan(a)));
  stair.grid = linearGrid(0.8, -0.02, 0.04);
  map.planes = {floor, stair};
  Connection c;
  c.plane_a = 0;
  c.plane_b = 1;
  c.endpoint0 = Vec3(2, -1, 0);
  c.endpoint1 = Vec3(2, 1, 0);
  map.connections = {c};
  return map;
}

MsFixture::MsFixture() {
  spec.planes = {0, 1};
  spec.connections = {0};
  spec.segments_per_part = {3, 2};
  spec.start_xy = (map.planes[0].world_from_plane.inverse() * Vec3(-1, 0.3, 0)).head<2>();
  spec.goal_xy = (map.planes[1].world_from_plane.inverse() * Vec3(4.5, -0.2, 0.67)).head<2>();
  spec.start_theta = 0.2;
  spec.start_v = 0.3;
  spec.goal_theta = 0.1;
}

std::vector<double> randomPoint(const MsProblem& p, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(static_cast<std::size_t>(p.numVariables()));
  for (double& v : x) v = 0.5 * u(*rng);
  for (int k = 0; k < p.numSegments(); ++k) x[static_cast<std::size_t>(p.durationVar(k))] = 1.0 + 0.5 * u(*rng);
  for (int k = 0; k < p.numKnots(); ++k) x[static_cast<std::size_t>(p.knotVar(k, 3))] = 1.2 * k + 0.3 * u(*rng);
  x[static_cast<std::size_t>(p.etaVar(0))] = 0.5 + 0.3 * u(*rng);
  return x;
}

}  // namespace planemap::testing
