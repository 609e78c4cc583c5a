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

}  // namespace
}  // namespace planemap
