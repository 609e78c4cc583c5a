#include "planemap/runtime/speed_limit.hpp"

#include <algorithm>
#include <cmath>

namespace planemap::runtime {

double slopeRatio(double ratio_at_30deg, double min_ratio, double inclination_rad) {
  const double deg30 = M_PI / 6.0;
  const double speed_ratio = std::clamp(1.0 - (1.0 - ratio_at_30deg) * inclination_rad / deg30, min_ratio, 1.0);
  return speed_ratio * speed_ratio;
}

double speedLimit(const RobotLimits& limits, double inclination_rad, double motion_heading_rad, double* d_heading,
                  double* d2_heading) {
  const double c = std::cos(motion_heading_rad), s = std::sin(motion_heading_rad);
  const double r = c >= 0.0 ? slopeRatio(limits.rising_speed_ratio_at_30deg, limits.min_speed_ratio, inclination_rad)
                            : slopeRatio(limits.declining_speed_ratio_at_30deg, limits.min_speed_ratio, inclination_rad);
  const double root = std::sqrt(r * c * c + s * s);
  // V = v_max √R with R = r + (1 − r) sin²: R' = (1 − r) sin 2ψ, R'' = 2 (1 − r) cos 2ψ.
  if (d_heading) *d_heading = limits.v_max_mps * (1.0 - r) * s * c / root;
  if (d2_heading) {
    const double R = root * root, dR = (1.0 - r) * 2.0 * s * c, d2R = 2.0 * (1.0 - r) * (c * c - s * s);
    *d2_heading = limits.v_max_mps * (d2R / (2.0 * root) - dR * dR / (4.0 * R * root));
  }
  return limits.v_max_mps * root;
}

}  // namespace planemap::runtime
