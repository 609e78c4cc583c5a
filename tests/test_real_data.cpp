// The real clouds of ../shared/data compile without error, and what is plainly there is found.
// Skipped, saying why, where ../shared/data is absent. What is not met yet is listed in
// docs/compiler-results.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>

#include "planemap/common/map_explain.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "shared_data.hpp"

namespace planemap::compiler {
namespace {

using testing::dataFile;

Map compile(const std::string& name) {
  Map map;
  CompileReport report;
  const Status s = compileFiles({dataFile(name)}, CompilerConfig{}, &map, &report);
  EXPECT_TRUE(s.ok()) << name << ": " << s.toString();
  std::printf("%s: %zu planes, %zu connections, %zu vertices, %zu edges in %.0f ms\n", name.c_str(), map.planes.size(),
              map.connections.size(), map.vertices.size(), map.edges.size(), report.total_ms);
  for (const Plane& p : map.planes) {
    std::printf("  plane %d %s incl %.1f deg offset %.2f\n", p.id, toString(p.kind), p.inclination_rad * 180 / M_PI, p.offset());
  }
  return map;
}


std::vector<int> neighbours(const Map& map, int plane) {
  std::vector<int> out;
  for (const Connection& c : map.connections) {
    if (c.plane_a == plane) out.push_back(c.plane_b);
    if (c.plane_b == plane) out.push_back(c.plane_a);
  }
  return out;
}

TEST(RealData, EntranceStairsGiveOneStairJoiningFloorAndLanding) {
  REQUIRE_SHARED_DATA("entrance_stairs.pcd");
  const Map map = compile("entrance_stairs.pcd");
  int stairs = 0, stair = -1;
  for (const Plane& p : map.planes) {
    if (p.kind == PlaneKind::kStair) ++stairs, stair = p.id;
  }
  ASSERT_EQ(stairs, 1);
  const std::vector<int> n = neighbours(map, stair);
  ASSERT_EQ(n.size(), 2u);
  const Plane& a = map.planes[static_cast<std::size_t>(n[0])];
  const Plane& b = map.planes[static_cast<std::size_t>(n[1])];
  EXPECT_EQ(a.kind, PlaneKind::kFloor);
  EXPECT_EQ(b.kind, PlaneKind::kFloor);
  // One below the stair's middle, one above: the floor and the landing.
  const double z = map.planes[static_cast<std::size_t>(stair)].world_from_plane.translation().z();
  EXPECT_LT(std::min(a.world_from_plane.translation().z(), b.world_from_plane.translation().z()), z);
  EXPECT_GT(std::max(a.world_from_plane.translation().z(), b.world_from_plane.translation().z()), z);
}

// A descending elevation map: steps of about 0.18 m with 0.5 m treads, a long tread, then two
// shallow steps. Plainly there: a stair plane, joined through the graph to a level plane.
TEST(RealData, StairsHeightmapGivesAStairJoinedToALevel) {
  REQUIRE_SHARED_DATA("stairs_heightmap.pcd");
  const Map map = compile("stairs_heightmap.pcd");
  bool joined = false;
  for (const Plane& p : map.planes) {
    if (p.kind != PlaneKind::kStair) continue;
    for (int n : neighbours(map, p.id)) joined = joined || map.planes[static_cast<std::size_t>(n)].kind == PlaneKind::kFloor;
  }
  EXPECT_TRUE(joined) << "no stair plane is connected to a level plane";
  EXPECT_FALSE(map.edges.empty()) << "the graph has no edge";
}

TEST(RealData, RoomScanGivesOneFloor) {
  REQUIRE_SHARED_DATA("room_scan.pcd");
  const Map map = compile("room_scan.pcd");
  // One floor: the ceiling seen from below, its pieces and the false stairs where walls meet it
  // are all dropped.
  ASSERT_EQ(map.planes.size(), 1u);
  const Plane& floor = map.planes[0];
  EXPECT_EQ(floor.kind, PlaneKind::kFloor);
  EXPECT_NEAR(floor.offset(), -1.27, 0.1);  // the scan's floor height
  std::size_t safe = 0;
  for (std::uint8_t s : floor.grid.states) safe += s == static_cast<std::uint8_t>(CellState::kSafe);
  EXPECT_GT(static_cast<double>(safe) * floor.grid.resolution_m * floor.grid.resolution_m, 10.0);
}


// A 0.15 m voxel map: its ramp is a staircase of 0.15 m voxel steps. Plainly there (the data
// README: "ground, raised platforms and a bridge near z 3 m, ramps"): the raised level near
// 3 m is reachable from the ground through the graph, up the ramp.
TEST(RealData, MultilayerScene20PlatformReachableFromTheGround) {
  REQUIRE_SHARED_DATA("multilayer_scene20.pcd");
  const Map map = compile("multilayer_scene20.pcd");
  int ground = -1;
  double ground_area = 0.0;
  for (const Plane& p : map.planes) {
    const double z = p.world_from_plane.translation().z();
    const double a = static_cast<double>(std::count(p.grid.states.begin(), p.grid.states.end(), static_cast<std::uint8_t>(CellState::kSafe)));
    if (p.kind == PlaneKind::kFloor && z < 0.5 && a > ground_area) ground = p.id, ground_area = a;
  }
  ASSERT_GE(ground, 0) << "no ground plane";
  const std::set<int> reach = reachablePlanes(map, ground);
  int raised = 0;
  for (const Plane& p : map.planes) {
    const double z = p.world_from_plane.translation().z();
    if (p.kind != PlaneKind::kFloor || z < 2.5 || z > 3.5) continue;
    ++raised;
    EXPECT_TRUE(reach.count(p.id)) << "the raised plane " << p.id << " at " << z << " m is not reachable from the ground";
  }
  EXPECT_GE(raised, 1) << "no raised level near 3 m";
}

// A 0.2 m voxel map of two helical ramp towers: the ramps are terraces one voxel high, cut into
// chains of inclined pieces joined along their seams. Plainly there (the data README: "several
// levels up to about 21 m, a flat yard between"): the top level (a floor of 100 m^2 or more
// above 19 m) is reachable from the yard (the largest floor) through the graph, up the east
// tower (the planner drives it: RuntimePlanRealData.SpiralRampsFromTheYardOntoTheTopLevel).
// What this does not show (docs/compiler-results.md): the west tower is not joined to the yard.
TEST(RealData, SpiralRampsTopLevelReachableFromTheYard) {
  REQUIRE_SHARED_DATA("spiral_ramps.pcd");
  const Map map = compile("spiral_ramps.pcd");
  auto safeArea = [](const Plane& p) {
    return static_cast<double>(std::count(p.grid.states.begin(), p.grid.states.end(), static_cast<std::uint8_t>(CellState::kSafe))) *
           p.grid.resolution_m * p.grid.resolution_m;
  };
  int yard = -1;
  double yard_area = 0.0;
  std::vector<int> tops;
  for (const Plane& p : map.planes) {
    if (p.kind != PlaneKind::kFloor) continue;
    if (safeArea(p) > yard_area) yard = p.id, yard_area = safeArea(p);
    if (safeArea(p) >= 100.0 && p.world_from_plane.translation().z() > 19.0) tops.push_back(p.id);
  }
  ASSERT_GE(yard, 0) << "no floor";
  ASSERT_FALSE(tops.empty()) << "no top level (a floor of 100 m^2 above 19 m)";
  int ramps = 0;
  for (const Plane& p : map.planes) ramps += p.kind == PlaneKind::kRamp ? 1 : 0;
  EXPECT_GE(ramps, 20) << "the helices are not read as chains of ramp pieces";
  const std::set<int> reach = reachablePlanes(map, yard);
  int reached = 0;
  for (int t : tops) reached += reach.count(t) ? 1 : 0;
  EXPECT_GE(reached, 1) << "no top level is reachable from the yard; " << reach.size() << " planes are";
}

}  // namespace
}  // namespace planemap::compiler
