#include <gtest/gtest.h>

#include <cmath>

#include "planemap/common/geometry.hpp"
#include "planemap/common/map.hpp"

namespace planemap {
namespace {

TEST(Geometry, SignedAreaAndContainment) {
  const Vec2List square = {Vec2(0, 0), Vec2(2, 0), Vec2(2, 2), Vec2(0, 2)};
  EXPECT_DOUBLE_EQ(signedArea(square), 4.0);
  const Vec2List cw(square.rbegin(), square.rend());
  EXPECT_DOUBLE_EQ(signedArea(cw), -4.0);
  const Vec2List ell = {Vec2(0, 0), Vec2(3, 0), Vec2(3, 1), Vec2(1, 1), Vec2(1, 3), Vec2(0, 3)};
  EXPECT_DOUBLE_EQ(signedArea(ell), 5.0);
  EXPECT_TRUE(pointInPolygon(ell, Vec2(0.5, 2.5)));
  EXPECT_TRUE(pointInPolygon(ell, Vec2(2.5, 0.5)));
  EXPECT_FALSE(pointInPolygon(ell, Vec2(2, 2)));
  EXPECT_FALSE(pointInPolygon(ell, Vec2(-0.1, 0.5)));
}

TEST(Geometry, SegmentDistanceMatchesBruteForce) {
  const Vec2 a(0, 0), b(4, 2);
  for (double x = -2; x <= 6; x += 0.7) {
    for (double y = -2; y <= 4; y += 0.9) {
      double best = 1e9;
      for (int k = 0; k <= 10000; ++k) best = std::min(best, (a + (b - a) * (k / 10000.0) - Vec2(x, y)).norm());
      EXPECT_NEAR(distanceToSegment(Vec2(x, y), a, b), best, 1e-3);
    }
  }
}

TEST(Geometry, PlaneFrameIsRightHandedWithAscentAsX) {
  const Vec3 n = Vec3(0.3, -0.2, 1.0).normalized();
  const Vec3 ascent = ascentDirection(n);
  EXPECT_NEAR(ascent.dot(n), 0.0, 1e-12);
  EXPECT_GT(ascent.z(), 0.0);
  // Moving along the ascent raises z faster than any other in-plane direction.
  const Isometry3 T = makePlaneFrame(-n, ascent, Vec3(1, 2, 3));  // a downward normal is flipped
  const Mat3 R = T.linear();
  EXPECT_TRUE((R.transpose() * R).isApprox(Mat3::Identity(), 1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(R.col(2).isApprox(n, 1e-12));
  EXPECT_TRUE(R.col(0).isApprox(ascent, 1e-12));
  for (double a = 0; a < 2 * M_PI; a += 0.1) {
    const Vec3 dir = std::cos(a) * R.col(0) + std::sin(a) * R.col(1);
    EXPECT_LE(dir.z(), ascent.z() + 1e-12);
  }
  EXPECT_NEAR(inclinationRad(n), std::acos(n.z()), 1e-12);
  EXPECT_TRUE(ascentDirection(Vec3::UnitZ()).isZero());
}

TEST(Geometry, GridCellLookup) {
  PlaneGrid g;
  g.origin_m = Vec2(-1.0, -0.5);
  g.resolution_m = 0.25;
  g.rows = 4;
  g.cols = 8;
  int r = -1, c = -1;
  ASSERT_TRUE(g.cellOf(Vec2(-0.9, -0.4), &r, &c));
  EXPECT_EQ(r, 0);
  EXPECT_EQ(c, 0);
  ASSERT_TRUE(g.cellOf(g.cellCenter(3, 7), &r, &c));
  EXPECT_EQ(r, 3);
  EXPECT_EQ(c, 7);
  EXPECT_FALSE(g.cellOf(Vec2(1.01, 0.0), &r, &c));
  EXPECT_FALSE(g.cellOf(Vec2(0.0, -0.51), &r, &c));
}

// The switch gate against brute force: sample the line finely, measure the distance between the
// point's projections onto the two planes, and compare with the interval switchGate returns.
TEST(Geometry, SwitchGateMatchesBruteForce) {
  auto projectionGap = [](const Isometry3& a, const Isometry3& b, const Vec3& x) {
    const Vec3 na = a.linear().col(2), nb = b.linear().col(2);
    const Vec3 pa = x - na.dot(x - a.translation()) * na, pb = x - nb.dot(x - b.translation()) * nb;
    return (pa - pb).norm();
  };
  // A crease (the line on both planes): the whole line.
  const Isometry3 floor = makePlaneFrame(Vec3::UnitZ(), Vec3::UnitX(), Vec3::Zero());
  const Isometry3 ramp = makePlaneFrame(Vec3(-0.2, 0.0, 1.0).normalized(), Vec3::UnitX(), Vec3::Zero());
  double lo = -1, hi = -1;
  EXPECT_TRUE(switchGate(floor, ramp, Vec3(0, -2, 0), Vec3(0, 3, 0), 0.005, &lo, &hi));
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  // A seam between two pieces whose ascents differ by 20 deg, the line across both at their
  // mean height: they meet at one point of it and part towards its ends.
  const Vec3 o(1.0, 2.0, 0.5);
  const Isometry3 p1 = makePlaneFrame(Vec3(-0.25, 0.0, 1.0).normalized(), Vec3::UnitX(), o);
  const Isometry3 p2 = makePlaneFrame(Vec3(-0.25 * std::cos(0.35), -0.25 * std::sin(0.35), 1.0).normalized(), Vec3::UnitX(), o);
  const Vec3 e0 = o + Vec3(0.3, -2.5, 0.0), e1 = o + Vec3(-0.2, 2.0, 0.0);
  for (double tol : {0.005, 0.05, 0.2}) {
    ASSERT_TRUE(switchGate(p1, p2, e0, e1, tol, &lo, &hi)) << tol;
    ASSERT_LT(lo, hi);
    for (int k = 0; k <= 2000; ++k) {
      const double eta = k / 2000.0;
      const bool inside = eta >= lo && eta <= hi;
      const double gap = projectionGap(p1, p2, e0 + eta * (e1 - e0));
      if (std::abs(eta - lo) > 1e-3 && std::abs(eta - hi) > 1e-3) {
        EXPECT_EQ(inside, gap <= tol) << tol << " eta " << eta << " gap " << gap;
      }
    }
  }
  // Too strict for any point of a line that misses the crossing: no gate, and the closest point.
  const Vec3 f0 = o + Vec3(0.0, 1.0, 0.0), f1 = o + Vec3(0.0, 3.0, 0.0);
  EXPECT_FALSE(switchGate(p1, p2, f0, f1, 0.005, &lo, &hi));
  EXPECT_DOUBLE_EQ(lo, hi);
  EXPECT_LE(projectionGap(p1, p2, f0 + lo * (f1 - f0)), projectionGap(p1, p2, f1) + 1e-12);
}

}  // namespace
}  // namespace planemap
