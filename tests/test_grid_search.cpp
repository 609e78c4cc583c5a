// A* on a plane grid (gridShortestPath) against Dijkstra over the whole grid (gridDistances).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "planemap/common/grid_search.hpp"

namespace planemap {
namespace {

PlaneGrid randomGrid(std::mt19937* rng, int rows, int cols) {
  PlaneGrid g;
  g.rows = rows;
  g.cols = cols;
  g.resolution_m = 0.1;
  g.states.assign(g.size(), 1);
  g.esdf_m.assign(g.size(), 1.0f);
  std::uniform_int_distribution<int> r(0, rows - 1), c(0, cols - 1), len(2, 15);
  for (int wall = 0; wall < rows / 3; ++wall) {  // random straight walls
    const int r0 = r(*rng), c0 = c(*rng), n = len(*rng);
    const bool horizontal = (*rng)() % 2;
    for (int i = 0; i < n; ++i) {
      const int rr = horizontal ? r0 : std::min(rows - 1, r0 + i), cc = horizontal ? std::min(cols - 1, c0 + i) : c0;
      g.esdf_m[g.index(rr, cc)] = 0.0f;
    }
  }
  return g;
}

TEST(GridSearch, AStarEqualsDijkstraAndItsPathIsConnected) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 30; ++trial) {
    const PlaneGrid g = randomGrid(&rng, 40, 55);
    std::uniform_int_distribution<int> cell(0, static_cast<int>(g.size()) - 1);
    const int from = cell(rng);
    if (g.esdf_m[static_cast<std::size_t>(from)] < 0.5f) continue;
    const std::vector<double> oracle = gridDistances(g, from, 0.5);
    for (int k = 0; k < 10; ++k) {
      const int to = cell(rng);
      std::vector<int> cells;
      const double d = gridShortestPath(g, from, to, 0.5, &cells);
      // A blocked target is still entered (callers judge it): from its best free neighbour.
      double want = oracle[static_cast<std::size_t>(to)];
      if (g.esdf_m[static_cast<std::size_t>(to)] < 0.5f) {
        want = INFINITY;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int r = to / g.cols + dr, c = to % g.cols + dc;
            if ((dr || dc) && r >= 0 && c >= 0 && r < g.rows && c < g.cols && g.esdf_m[g.index(r, c)] >= 0.5f)
              want = std::min(want, oracle[g.index(r, c)] + g.resolution_m * std::hypot(dr, dc));
          }
        if (to == from) want = 0.0;
      }
      if (!std::isfinite(want)) {
        EXPECT_FALSE(std::isfinite(d));
        EXPECT_TRUE(cells.empty());
        continue;
      }
      ASSERT_NEAR(d, want, 1e-9) << "trial " << trial;
      ASSERT_FALSE(cells.empty());
      EXPECT_EQ(cells.front(), from);
      EXPECT_EQ(cells.back(), to);
      double length = 0.0;
      for (std::size_t i = 1; i < cells.size(); ++i) {
        const int dr = std::abs(cells[i] / g.cols - cells[i - 1] / g.cols), dc = std::abs(cells[i] % g.cols - cells[i - 1] % g.cols);
        ASSERT_LE(std::max(dr, dc), 1);
        if (cells[i] != to) {
          ASSERT_GE(g.esdf_m[static_cast<std::size_t>(cells[i])], 0.5f);
        }
        length += g.resolution_m * std::hypot(dr, dc);
      }
      EXPECT_NEAR(length, d, 1e-9);
    }
  }
}

}  // namespace
}  // namespace planemap
