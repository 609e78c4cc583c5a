// The drivable path (the optimiser's starting path) on random rooms whose ESDF is the exact
// distance to their obstacle cells: it keeps the clearance its grid path had (or the target, if
// less), ends where the grid path ends, is no longer than it, and its samples' headings and
// curvatures are those of the curve through them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planemap/common/grid_search.hpp"
#include "planemap/runtime/drivable_path.hpp"
#include "planemap/runtime/esdf_lookup.hpp"

namespace planemap::runtime {
namespace {

/// A 12 × 8 m room at 0.1 m with walls round it and random boxes; the ESDF by brute force.
PlaneGrid randomRoom(std::mt19937* rng) {
  PlaneGrid g;
  g.origin_m = Vec2(-6, -4);
  g.resolution_m = 0.1;
  g.cols = 120;
  g.rows = 80;
  g.states.assign(g.size(), static_cast<std::uint8_t>(CellState::kSafe));
  std::vector<bool> obstacle(g.size(), false);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (r == 0 || c == 0 || r == g.rows - 1 || c == g.cols - 1) obstacle[g.index(r, c)] = true;
  std::uniform_int_distribution<int> rr(5, 70), cc(5, 110), size(3, 12);
  for (int b = 0; b < 6; ++b) {
    const int r0 = rr(*rng), c0 = cc(*rng), h = size(*rng), w = size(*rng);
    for (int r = r0; r < std::min(g.rows, r0 + h); ++r)
      for (int c = c0; c < std::min(g.cols, c0 + w); ++c) obstacle[g.index(r, c)] = true;
  }
  std::vector<Vec2> obstacles;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (obstacle[g.index(r, c)]) obstacles.push_back(g.cellCenter(r, c));
  g.esdf_m.resize(g.size());
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      double d = 1e9;
      for (const Vec2& o : obstacles) d = std::min(d, (o - g.cellCenter(r, c)).norm());
      g.esdf_m[g.index(r, c)] = static_cast<float>(obstacle[g.index(r, c)] ? 0.0 : d);
    }
  return g;
}

double polylineLength(const Vec2List& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

TEST(DrivablePath, KeepsClearanceEndsAndShortensOnRandomRooms) {
  std::mt19937 rng(9);
  const double d_s = 0.3;
  DrivablePathConfig config;
  int checked = 0, rounded = 0;
  PlaneGrid g;
  for (int trial = 0; trial < 60 && checked < 25; ++trial) {
    if (trial % 6 == 0) g = randomRoom(&rng);  // a few paths per room
    std::uniform_int_distribution<int> cell(0, static_cast<int>(g.size()) - 1);
    const int from = cell(rng), to = cell(rng);
    if (g.esdf_m[static_cast<std::size_t>(from)] < d_s || g.esdf_m[static_cast<std::size_t>(to)] < d_s) continue;
    std::vector<int> cells;
    if (!std::isfinite(gridShortestPath(g, from, to, d_s, &cells)) || cells.size() < 10) continue;
    Vec2List line;
    for (int c : cells) line.push_back(g.cellCenter(c / g.cols, c % g.cols));
    double least = 1e9;  // the grid path's own clearance, along it
    for (std::size_t i = 1; i < line.size(); ++i)
      for (int k = 0; k <= 10; ++k) least = std::min(least, esdfBilinear(g, line[i - 1] + (line[i] - line[i - 1]) * (k / 10.0)));
    const std::vector<PathSample> path = drivablePath(g, line, config);
    ASSERT_GE(path.size(), 2u);
    EXPECT_LT((path.front().xy - line.front()).norm(), 1e-9);
    EXPECT_LT((path.back().xy - line.back()).norm(), 1e-9);
    EXPECT_NEAR(path.front().s, 0.0, 1e-12);
    EXPECT_LE(path.back().s, polylineLength(line) + 1e-9);
    // Clearance along the whole curve, sampled finely between the samples.
    const double need = std::min(config.clearance_m, least) - 0.011;
    for (std::size_t i = 1; i < path.size(); ++i) {
      for (int k = 0; k <= 4; ++k) {
        const Vec2 p = path[i - 1].xy + (path[i].xy - path[i - 1].xy) * (k / 4.0);
        ASSERT_GE(esdfBilinear(g, p), need) << "trial " << trial << " sample " << i;
      }
      // Arc length, heading and curvature agree with the samples' positions.
      const Vec2 step = path[i].xy - path[i - 1].xy;
      EXPECT_NEAR(path[i].s - path[i - 1].s, step.norm(), 2e-3 * std::max(1.0, step.norm()));
      // The chord leaves in the sample's heading plus half the turn its curvature makes over it
      // (a sharp corner turns at the sample after it, in place).
      if (step.norm() > 1e-6) {
        const double chord = path[i - 1].heading + 0.5 * path[i - 1].curvature * step.norm();
        EXPECT_LT(std::abs(std::remainder(std::atan2(step.y(), step.x()) - chord, 2 * M_PI)), 1e-3) << "sample " << i;
      }
      if (path[i].curvature != 0.0) {
        ++rounded;
        if (path[i - 1].curvature == path[i].curvature && step.norm() > 1e-6) {
          EXPECT_NEAR((path[i].heading - path[i - 1].heading) / step.norm(), path[i].curvature, 0.02 * std::abs(path[i].curvature));
        }
      }
    }
    ++checked;
  }
  EXPECT_GE(checked, 20);
  EXPECT_GT(rounded, 0) << "no corner was rounded";
}

TEST(DrivablePath, StraightWhereNothingIsInTheWayAndFixedPointsStay) {
  PlaneGrid g;
  g.origin_m = Vec2(0, 0);
  g.resolution_m = 0.1;
  g.rows = g.cols = 50;
  g.states.assign(g.size(), static_cast<std::uint8_t>(CellState::kSafe));
  g.esdf_m.assign(g.size(), 2.0f);
  const Vec2List zigzag = {Vec2(0.5, 0.5), Vec2(1.5, 1.0), Vec2(2.5, 1.5), Vec2(3.5, 1.0), Vec2(4.5, 0.5)};
  const std::vector<PathSample> straight = drivablePath(g, zigzag, DrivablePathConfig{});
  EXPECT_NEAR(straight.back().s, 4.0, 1e-9);  // one line from end to end
  for (const PathSample& p : straight) EXPECT_NEAR(p.heading, 0.0, 1e-12);
  // With the middle point fixed it is kept: a 53° corner, rounded by the largest arc (1 m),
  // which passes r (1 / cos 26.6° − 1) = 0.118 m inside it.
  std::vector<bool> fixed(zigzag.size(), false);
  fixed[2] = true;
  const std::vector<PathSample> kept = drivablePath(g, zigzag, DrivablePathConfig{}, fixed);
  double closest = 1e9;
  for (const PathSample& p : kept) closest = std::min(closest, (p.xy - zigzag[2]).norm());
  EXPECT_NEAR(closest, 0.118, 0.01);
  EXPECT_GT(kept.back().s, 4.3);
  EXPECT_LT(kept.back().s, 2 * std::sqrt(5.0));
}

}  // namespace
}  // namespace planemap::runtime
