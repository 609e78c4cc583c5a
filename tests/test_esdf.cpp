// The exact ESDF against a brute-force signed distance on random grids.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planemap/compiler/stages.hpp"

namespace planemap {
namespace {

double bruteForce(const PlaneGrid& g, int r, int c) {
  const bool obstacle = isObstacle(g.state(r, c));
  double best = 1e300;
  for (int rr = 0; rr < g.rows; ++rr) {
    for (int cc = 0; cc < g.cols; ++cc) {
      if (isObstacle(g.state(rr, cc)) == obstacle) continue;
      best = std::min(best, std::hypot(rr - r, cc - c));
    }
  }
  return (obstacle ? -best : best) * g.resolution_m;
}

TEST(Esdf, MatchesBruteForceOnRandomGrids) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    PlaneGrid g;
    g.rows = 5 + static_cast<int>(rng() % 40);
    g.cols = 5 + static_cast<int>(rng() % 40);
    g.resolution_m = 0.05 + 0.01 * trial;
    g.states.resize(g.size());
    const double p_obstacle = 0.02 + 0.05 * (trial % 6);
    std::uniform_real_distribution<double> u(0, 1);
    for (auto& s : g.states) {
      const double x = u(rng);
      s = static_cast<std::uint8_t>(x < p_obstacle / 3   ? CellState::kUnknown
                                    : x < 2 * p_obstacle / 3 ? CellState::kOccupied
                                    : x < p_obstacle         ? CellState::kBoundary
                                    : x < 0.5                ? CellState::kSafe
                                    : x < 0.75               ? CellState::kOverlap
                                                             : CellState::kInterline);
    }
    compiler::computeEsdf(&g);
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        ASSERT_NEAR(g.esdf_m[g.index(r, c)], bruteForce(g, r, c), 1e-5) << "trial " << trial << " cell " << r << "," << c;
      }
    }
  }
}

TEST(Esdf, GridWithoutObstaclesIsBoundedAndFinite) {
  PlaneGrid g;
  g.rows = 4;
  g.cols = 7;
  g.states.assign(g.size(), static_cast<std::uint8_t>(CellState::kSafe));
  compiler::computeEsdf(&g);
  for (float d : g.esdf_m) {
    EXPECT_TRUE(std::isfinite(d));
    EXPECT_GT(d, 0.0f);
  }
}

}  // namespace
}  // namespace planemap
