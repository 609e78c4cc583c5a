#include "plan_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "planemap/common/geometry.hpp"

namespace planemap::testing {

using namespace planemap::runtime;
namespace {
double angleDiff(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * M_PI)); }
}  // namespace

Query queryOf(const scenes::QuerySpec& q) {
  Query out;
  out.start.position = q.start.head<3>();
  out.start.yaw_rad = q.start[3];
  out.goal.position = q.goal.head<3>();
  out.goal.yaw_rad = q.goal[3];
  return out;
}

void checkPlan(const Map& map, const Query& q, const PlanResult& r, const PlannerConfig& config, const std::string& what) {
  ASSERT_EQ(r.status, PlanStatus::kOk) << what << ": " << r.message;
  const Trajectory& t = r.trajectory;
  ASSERT_FALSE(t.empty());
  // Constraints at 50 Hz, within 1 %.
  const TrajectoryCheck c = checkTrajectory(t, map, config.robot, 50.0);
  EXPECT_LE(c.worstViolation(), 0.01) << what << ": " << c.worstName() << " speed " << c.max_speed_ratio << " coupling "
                                      << c.max_coupling_ratio << " accel " << c.max_accel_ratio << " stair "
                                      << c.max_stair_ratio << " esdf " << c.min_esdf_ratio;
  // Start and goal poses.
  Location s, g;
  ASSERT_TRUE(locate(map, q.start.position, config.locate, &s));
  ASSERT_TRUE(locate(map, q.goal.position, config.locate, &g));
  const State a = t.sample(0.0), b = t.sample(t.duration());
  EXPECT_LT((a.position - s.world).norm(), 0.01) << what;
  EXPECT_LT((b.position - g.world).norm(), 0.01) << what;
  EXPECT_LT(angleDiff(a.yaw, q.start.yaw_rad), 1.0 * M_PI / 180) << what;
  EXPECT_LT(angleDiff(b.yaw, q.goal.yaw_rad), 1.0 * M_PI / 180) << what;
  EXPECT_NEAR(b.v, 0.0, 1e-6) << what;
  EXPECT_NEAR(b.omega, 0.0, 1e-6) << what;
  // Plane switches: on the connection line within 1 cm, continuous position, yaw, v, ω.
  const auto& segs = t.segments();
  int switches = 0;
  for (std::size_t k = 1; k < segs.size(); ++k) {
    const double ts = segs[k].t0;
    const State before = t.sample(ts - 1e-9), after = t.sample(ts + 1e-9);
    EXPECT_LT((before.position - after.position).norm(), 0.01) << what << " knot " << k;
    EXPECT_NEAR(before.v, after.v, 1e-6) << what << " knot " << k;
    EXPECT_NEAR(before.omega, after.omega, 1e-6) << what << " knot " << k;
    if (segs[k].plane == segs[k - 1].plane) {
      EXPECT_LT(angleDiff(before.yaw, after.yaw), 1e-4) << what << " knot " << k;
      continue;
    }
    ++switches;
    // The heading's world yaw is continuous up to the inclined plane's projection (< 2°).
    EXPECT_LT(angleDiff(before.yaw, after.yaw), 2.0 * M_PI / 180) << what << " switch at knot " << k;
    double best = 1e9;
    for (const Connection& cn : map.connections) {
      const bool joins = (cn.plane_a == segs[k - 1].plane && cn.plane_b == segs[k].plane) ||
                         (cn.plane_b == segs[k - 1].plane && cn.plane_a == segs[k].plane);
      if (joins) best = std::min(best, distanceToSegment(before.position, cn.endpoint0, cn.endpoint1));
    }
    EXPECT_LT(best, 0.01) << what << " switch at knot " << k << " is " << best << " m off the line";
  }
  EXPECT_EQ(switches + 1, static_cast<int>(r.planes.size())) << what;
  EXPECT_LT(r.switch_gap_m, 0.01) << what << ": the result reports a jump at a plane switch";
}

}  // namespace planemap::testing
