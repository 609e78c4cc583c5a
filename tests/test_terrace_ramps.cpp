// The terrace stage against a ramp whose truth is known: a straight ramp and a helical one,
// sampled on a 0.2 m lattice with their heights rounded to 0.2 m steps, as a voxel map stores
// them.
#include <gtest/gtest.h>

#include <cmath>

#include "planemap/common/map_explain.hpp"
#include "planemap/compiler/config.hpp"
#include "planemap/compiler/pipeline.hpp"

namespace planemap::compiler {
namespace {

constexpr double kQ = 0.2;  // lattice step, horizontal and vertical [m]

double quantised(double z) { return kQ * std::round(z / kQ); }

/// A yard (z 0, x in [-10, 0)) and a landing (z = rise, x in [10, 20)), both 10 m square and so
/// deeper than any terrace of a ramp (terraces.max_tread_depth_m), joined by a ramp 4 m wide
/// rising `rise` over x in [0, 10).
PointCloud straightRamp(double rise) {
  PointCloud c;
  for (int i = -50; i < 100; ++i) {
    for (int j = -15; j <= 35; ++j) {
      const double x = i * kQ, y = j * kQ;
      const bool on_ramp = x >= 0.0 && x < 10.0;
      if (on_ramp && (y < 0.0 || y > 4.0)) continue;
      const double z = x < 0 ? 0.0 : x < 10.0 ? rise * x / 10.0 : rise;
      c.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(quantised(z)));
    }
  }
  return c;
}

Map compile(const PointCloud& cloud, const CompilerConfig& config = CompilerConfig{}) {
  Map map;
  CompileReport report;
  const Status s = compileCloud(cloud, config, &map, &report, nullptr);
  EXPECT_TRUE(s.ok()) << s.message();
  return map;
}

bool joined(const Map& map, int a, int b) {
  for (const Connection& c : map.connections) {
    if ((c.plane_a == a && c.plane_b == b) || (c.plane_a == b && c.plane_b == a)) return true;
  }
  return false;
}

TEST(TerraceRamps, QuantisedStraightRampIsOneRampJoiningYardAndLanding) {
  const double rise = 1.0;  // 5.7 deg, terraces 2 m (10 cells) deep
  const Map map = compile(straightRamp(rise));
  int ramp = -1, yard = -1, landing = -1;
  for (const Plane& p : map.planes) {
    const double z = p.world_from_plane.translation().z();
    if (p.kind == PlaneKind::kRamp) {
      EXPECT_EQ(ramp, -1) << "more than one ramp plane";
      ramp = p.id;
      EXPECT_NEAR(p.inclination_rad, std::atan(rise / 10.0), 0.5 * M_PI / 180.0);
      // Ascent along +x: the plane's x axis points up the slope.
      const Vec3 ax = p.world_from_plane.linear().col(0);
      EXPECT_GT(ax.x(), 0.99);
      // The plane passes through the middle of the staircase: height rise/2 at x = 5.
      const Vec3 n = p.world_from_plane.linear().col(2), o = p.world_from_plane.translation();
      const double z_at_5 = o.z() - (n.x() * (5.0 - o.x()) + n.y() * (2.0 - o.y())) / n.z();
      EXPECT_NEAR(z_at_5, 0.5 * rise, 0.05);
    } else if (std::abs(z) < 0.05) {
      yard = p.id;
    } else if (std::abs(z - rise) < 0.05) {
      landing = p.id;
    }
  }
  ASSERT_GE(ramp, 0) << "no ramp plane";
  ASSERT_GE(yard, 0);
  ASSERT_GE(landing, 0);
  EXPECT_TRUE(joined(map, ramp, yard));
  EXPECT_TRUE(joined(map, ramp, landing));
  EXPECT_GE(map.edges.size(), 1u) << "no way across the ramp in the graph";
}

TEST(TerraceRamps, WithTheStageOffTheTerracesStayLevel) {
  CompilerConfig config;
  config.terraces.max_quantum_m = 0.0;
  const Map map = compile(straightRamp(1.0), config);
  for (const Plane& p : map.planes) EXPECT_NE(p.kind, PlaneKind::kRamp) << "plane " << p.id;
}

TEST(TerraceRamps, SteepStaircaseIsLeftToTheStairStage) {
  // 2 m over 10 m in 0.2 m steps: terraces 5 cells deep, shallower than min_tread_cells.
  const Map map = compile(straightRamp(2.0));
  for (const Plane& p : map.planes) EXPECT_NE(p.kind, PlaneKind::kRamp) << "plane " << p.id;
}

TEST(TerraceRamps, HelicalRampIsAChainOfConnectedPieces) {
  // A half-turn helix of radius 8-12 m rising 2.4 m (4.4 deg at r = 10 m), from a yard at z 0
  // (y < 0, x > 0) to a landing at 2.4 m (y < 0, x < 0), both 10 m deep.
  PointCloud c;
  for (int i = -80; i <= 80; ++i) {
    for (int j = -50; j <= 65; ++j) {
      const double x = i * kQ, y = j * kQ, r = std::hypot(x, y);
      double z;
      if (y < 0.0 && y >= -10.0 && x > 5.0 && x < 15.0) {
        z = 0.0;
      } else if (y < 0.0 && y >= -10.0 && x < -5.0 && x > -15.0) {
        z = 2.4;
      } else if (y >= 0.0 && r >= 8.0 && r <= 12.0) {
        z = 2.4 * std::atan2(y, x) / M_PI;
      } else {
        continue;
      }
      c.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(quantised(z)));
    }
  }
  const Map map = compile(c);
  int yard = -1, landing = -1, ramps = 0;
  for (const Plane& p : map.planes) {
    const double z = p.world_from_plane.translation().z();
    if (p.kind == PlaneKind::kRamp) ++ramps;
    else if (std::abs(z) < 0.05) yard = p.id;
    else if (std::abs(z - 2.4) < 0.05) landing = p.id;
  }
  ASSERT_GE(yard, 0);
  ASSERT_GE(landing, 0);
  EXPECT_GE(ramps, 2) << "a curved ramp needs several planar pieces";
  const bool reached = reachablePlanes(map, yard).count(landing) > 0;
  EXPECT_TRUE(reached) << "the landing is not reachable from the yard (" << ramps << " ramp pieces, "
                       << map.connections.size() << " connections, " << map.edges.size() << " edges)";
}

/// A tight helix, as the inner lane of a parking-garage tower: radius 1-6 m, rising 7 m per turn
/// (15.6 deg at r = 4 m; 10.5 deg at its outer edge, 48 deg at its inner one), half a turn
/// (y >= 0) from a yard at z 0 (x > 3, y < 0) to a landing at 3.5 m (x < -3, y < 0), both
/// deeper than any terrace. Its terraces are about 4 cells deep mid-lane, under
/// min_tread_cells, and twist more across the lane than one plane through two of them follows.
constexpr double kHelixRise = 7.0, kHelixTurn = 0.5, kHelixInner = 1.0, kHelixOuter = 6.0;
PointCloud tightHelix() {
  PointCloud c;
  for (int i = -60; i <= 60; ++i) {
    for (int j = -60; j <= 40; ++j) {
      const double x = i * kQ, y = j * kQ, r = std::hypot(x, y);
      double a = std::atan2(y, x);  // 0 at +x, rising counter-clockwise
      if (a < -0.5 * M_PI) a += 2.0 * M_PI;
      double z;
      if (y < 0.0 && y >= -10.0 && x > 3.0 && x < 12.0 && !(r <= kHelixOuter && a >= 0.0)) {
        z = 0.0;
      } else if (r >= kHelixInner && r <= kHelixOuter && a >= 0.0 && a <= kHelixTurn * 2.0 * M_PI) {
        z = kHelixRise * a / (2.0 * M_PI);
      } else if (x < -3.0 && x > -12.0 && y < 0.0 && y >= -10.0 && a > kHelixTurn * 2.0 * M_PI) {
        z = kHelixRise * kHelixTurn;
      } else {
        continue;
      }
      c.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(quantised(z)));
    }
  }
  return c;
}

/// Whether the landing of tightHelix() is reachable from its yard through the graph of `map`.
bool helixLandingReached(const Map& map) {
  int yard = -1, landing = -1;
  for (const Plane& p : map.planes) {
    const double z = p.world_from_plane.translation().z();
    if (p.kind == PlaneKind::kRamp) continue;
    if (std::abs(z) < 0.1) yard = p.id;
    if (std::abs(z - kHelixRise * kHelixTurn) < 0.15) landing = p.id;
  }
  EXPECT_GE(yard, 0) << "no yard";
  EXPECT_GE(landing, 0) << "no landing";
  return yard >= 0 && landing >= 0 && reachablePlanes(map, yard).count(landing) > 0;
}

TEST(TerraceRamps, TightHelixIsAChainOfSteeperTrimmedPieces) {
  const PointCloud cloud = tightHelix();
  const Map map = compile(cloud);
  int ramps = 0;
  for (const Plane& p : map.planes) {
    if (p.kind != PlaneKind::kRamp) continue;
    ++ramps;
    // Each piece lies on the helicoid: its slope between the helix's at the outer edge and at
    // r = 2 m, its centre's height the helix's at its angle within a step.
    const Vec3 o = p.world_from_plane.translation();
    const double slope = std::tan(p.inclination_rad);
    EXPECT_GT(slope, kHelixRise / (2.0 * M_PI * kHelixOuter) - 0.02) << "plane " << p.id;
    EXPECT_LT(slope, kHelixRise / (2.0 * M_PI * 2.0)) << "plane " << p.id;
    double a = std::atan2(o.y(), o.x());
    if (a < -0.5 * M_PI) a += 2.0 * M_PI;
    const double r = std::hypot(o.x(), o.y());
    if (r > kHelixInner && r < kHelixOuter && a > 0.2 && a < kHelixTurn * 2.0 * M_PI - 0.2) {
      EXPECT_NEAR(o.z(), kHelixRise * a / (2.0 * M_PI), kQ) << "plane " << p.id;
    }
  }
  EXPECT_GE(ramps, 4) << "a tight helix needs several planar pieces";
  EXPECT_TRUE(helixLandingReached(map)) << "the landing is not reachable from the yard (" << ramps << " ramp pieces, "
                                        << map.connections.size() << " connections, " << map.edges.size() << " edges)";

  // Each rule is needed: without the helix rule its terraces are a stair's, too shallow for a
  // straight ramp; with pieces that keep every point no two terraces fit one plane at its foot.
  CompilerConfig straight_only;
  straight_only.terraces.min_helix_tread_cells = 0.0;
  EXPECT_FALSE(helixLandingReached(compile(cloud, straight_only))) << "reached without the helix rule";
  CompilerConfig untrimmed;
  untrimmed.terraces.helix_keep_fraction = 1.0;
  EXPECT_FALSE(helixLandingReached(compile(cloud, untrimmed))) << "reached without trimming";
}

}  // namespace
}  // namespace planemap::compiler
