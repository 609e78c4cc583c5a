// Runtime locate and search on compiled scenes, against Dijkstra on the full multi-plane grid.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <thread>

#include "planemap/common/grid_search.hpp"
#include "planemap/runtime/graph_search.hpp"
#include "compiled_scene.hpp"

namespace planemap::runtime {
namespace {

using Compiled = planemap::testing::CompiledScene;
const Compiled& compiled(const std::string& name) { return planemap::testing::compiledScene(name); }

/// Oracle: Dijkstra over every free cell of every plane, planes joined wherever a connection
/// line passes through a free cell of both.
double fullGridDistance(const Map& map, const Location& s, const Location& g, double clearance) {
  std::vector<std::size_t> base(map.planes.size() + 1, 0);
  for (std::size_t i = 0; i < map.planes.size(); ++i) base[i + 1] = base[i] + map.planes[i].grid.size();
  const std::size_t N = base.back();
  std::vector<std::vector<std::pair<std::size_t, double>>> links(N);
  auto cellOf = [&](int plane, const Vec3& w) -> long {
    const Plane& p = map.planes[static_cast<std::size_t>(plane)];
    const Vec3 q = p.world_from_plane.inverse() * w;
    int r, c;
    if (!p.grid.cellOf(q.head<2>(), &r, &c)) return -1;
    if (p.grid.esdf_m[p.grid.index(r, c)] < clearance) return -1;
    return static_cast<long>(p.grid.index(r, c));
  };
  for (const Connection& c : map.connections) {
    const double len = (c.endpoint1 - c.endpoint0).norm();
    for (double t = 0; t <= len; t += 0.02) {
      const Vec3 w = c.endpoint0 + (c.endpoint1 - c.endpoint0) * (t / len);
      const long a = cellOf(c.plane_a, w), b = cellOf(c.plane_b, w);
      if (a < 0 || b < 0) continue;
      links[base[static_cast<std::size_t>(c.plane_a)] + static_cast<std::size_t>(a)].push_back({base[static_cast<std::size_t>(c.plane_b)] + static_cast<std::size_t>(b), 0.0});
      links[base[static_cast<std::size_t>(c.plane_b)] + static_cast<std::size_t>(b)].push_back({base[static_cast<std::size_t>(c.plane_a)] + static_cast<std::size_t>(a), 0.0});
    }
  }
  std::vector<double> dist(N, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const long sc = cellOf(s.plane, s.world), gc = cellOf(g.plane, g.world);
  if (sc < 0 || gc < 0) return -1;
  const std::size_t src = base[static_cast<std::size_t>(s.plane)] + static_cast<std::size_t>(sc);
  const std::size_t dst = base[static_cast<std::size_t>(g.plane)] + static_cast<std::size_t>(gc);
  dist[src] = 0;
  open.emplace(0.0, src);
  while (!open.empty()) {
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[u]) continue;
    if (u == dst) return d;
    std::size_t plane = 0;
    while (base[plane + 1] <= u) ++plane;
    const PlaneGrid& grid = map.planes[plane].grid;
    const int cell = static_cast<int>(u - base[plane]);
    const int r = cell / grid.cols, cc = cell % grid.cols;
    auto relax = [&](std::size_t v, double w) {
      if (d + w < dist[v]) dist[v] = d + w, open.emplace(d + w, v);
    };
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (!dr && !dc) continue;
        const int rr = r + dr, c2 = cc + dc;
        if (rr < 0 || c2 < 0 || rr >= grid.rows || c2 >= grid.cols) continue;
        if (grid.esdf_m[grid.index(rr, c2)] < clearance) continue;
        relax(base[plane] + grid.index(rr, c2), std::hypot(dr, dc) * grid.resolution_m);
      }
    }
    for (const auto& [v, w] : links[u]) relax(v, w);
  }
  return std::numeric_limits<double>::infinity();
}

Location at(const Map& map, const Eigen::Vector4d& pose) {
  Location l;
  EXPECT_TRUE(locate(map, pose.head<3>(), LocateConfig{}, &l)) << pose.transpose();
  return l;
}

TEST(RuntimeLocate, QueriesLandOnTheirPlanesAndBadPosesDoNot) {
  const Compiled& c = compiled("multilayer");
  for (const scenes::QuerySpec& q : c.scene.queries) {
    for (const Eigen::Vector4d& pose : {Eigen::Vector4d(q.start), Eigen::Vector4d(q.goal)}) {
      const Location l = at(c.map, pose);
      EXPECT_NEAR(l.world.z(), pose.z(), 0.05) << q.name;
      EXPECT_LT(std::abs(l.height_m), 0.05) << q.name;
    }
  }
  Location l;
  EXPECT_FALSE(locate(c.map, Vec3(100, 100, 0), LocateConfig{}, &l));
  EXPECT_FALSE(locate(c.map, Vec3(10, 5, 1.5), LocateConfig{}, &l));  // mid-air between levels
  EXPECT_FALSE(locate(c.map, Vec3(std::nan(""), 5, 0), LocateConfig{}, &l));
  // Standing on level 1 right above level 0: level 1 wins.
  ASSERT_TRUE(locate(c.map, Vec3(8, 18, 3.1), LocateConfig{}, &l));
  EXPECT_NEAR(l.world.z(), 3.0, 0.05);
}

TEST(RuntimeSearch, MatchesDijkstraOnTheFullGrid) {
  // building: no path yet (its lowest flight lacks an in-plane edge, docs/runtime.md).
  for (const char* name : {"multilayer", "platform"}) {
    const Compiled& c = compiled(name);
    for (const scenes::QuerySpec& q : c.scene.queries) {
      const Location s = at(c.map, q.start), g = at(c.map, q.goal);
      SearchResult r;
      ASSERT_EQ(searchPath(c.map, s, g, SearchConfig{}, &r), PlanStatus::kOk) << name << "/" << q.name;
      const double oracle = fullGridDistance(c.map, s, g, SearchConfig{}.clearance_m);
      ASSERT_TRUE(std::isfinite(oracle)) << name << "/" << q.name;
      // Through the graph's vertices the path can only be as short as the free optimum, and
      // the detour to a vertex on each line is bounded by the lines' lengths.
      EXPECT_GE(r.cost_m, oracle - 1e-6) << name << "/" << q.name;
      EXPECT_LE(r.cost_m, 1.25 * oracle + 2.0) << name << "/" << q.name;
      EXPECT_EQ(r.planes.front(), s.plane);
      EXPECT_EQ(r.planes.back(), g.plane);
      ASSERT_GE(r.path.size(), 2u);
      for (std::size_t k = 1; k < r.path.size(); ++k) {
        EXPECT_LT((r.path[k] - r.path[k - 1]).norm(), 0.5) << name << "/" << q.name << " gap at " << k;
      }
      std::printf("%s/%s: %zu planes, cost %.2f m, full-grid optimum %.2f m\n", name, q.name.c_str(), r.planes.size(),
                  r.cost_m, oracle);
    }
  }
}

TEST(RuntimeSearch, SamePlaneEqualsTheGridOptimum) {
  const Compiled& c = compiled("platform");
  const Location s = at(c.map, Eigen::Vector4d(2, 5, 0, 0)), g = at(c.map, Eigen::Vector4d(10, 2, 0, 0));
  ASSERT_EQ(s.plane, g.plane);
  SearchResult r;
  ASSERT_EQ(searchPath(c.map, s, g, SearchConfig{}, &r), PlanStatus::kOk);
  EXPECT_NEAR(r.cost_m, fullGridDistance(c.map, s, g, SearchConfig{}.clearance_m), 1e-9);
  EXPECT_EQ(r.planes.size(), 1u);
}

TEST(RuntimeSearch, RefusesOccupiedEndsAndUnreachableGoals) {
  const Compiled& c = compiled("platform");
  SearchResult r;
  const Location free_start = at(c.map, Eigen::Vector4d(2, 5, 0, 0));
  const Location in_wall = at(c.map, Eigen::Vector4d(15, 1, 0, 0));  // on the divider's footprint
  EXPECT_EQ(searchPath(c.map, in_wall, free_start, SearchConfig{}, &r), PlanStatus::kStartOccupied);
  EXPECT_EQ(searchPath(c.map, free_start, in_wall, SearchConfig{}, &r), PlanStatus::kGoalOccupied);
  // Without the graph the far side of the wall cannot be reached.
  Map cut = c.map;
  cut.edges.clear();
  cut.vertices.clear();
  const Location far_side = at(c.map, Eigen::Vector4d(28, 5, 0, 0));
  EXPECT_EQ(searchPath(cut, free_start, far_side, SearchConfig{}, &r), PlanStatus::kNoValidPath);
}

TEST(RuntimeSearch, OneMapSharedByThreads) {
  const Compiled& c = compiled("multilayer");
  const scenes::QuerySpec& q = c.scene.queries.front();
  const Location s = at(c.map, q.start), g = at(c.map, q.goal);
  SearchResult ref;
  ASSERT_EQ(searchPath(c.map, s, g, SearchConfig{}, &ref), PlanStatus::kOk);
  std::vector<double> costs(4, -1);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      SearchResult r;
      for (int k = 0; k < 3; ++k) {
        if (searchPath(c.map, s, g, SearchConfig{}, &r) == PlanStatus::kOk) costs[static_cast<std::size_t>(t)] = r.cost_m;
      }
    });
  }
  for (auto& th : threads) th.join();
  for (double cost : costs) EXPECT_EQ(cost, ref.cost_m);
}

}  // namespace
}  // namespace planemap::runtime
