#include "planemap/runtime/esdf_lookup.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace planemap::runtime {

double esdfBilinear(const PlaneGrid& g, const Vec2& p, Vec2* gradient) {
  const double res = g.resolution_m;
  const double u = (p.x() - g.origin_m.x()) / res - 0.5, v = (p.y() - g.origin_m.y()) / res - 0.5;
  // NaN or infinity (an optimiser iterate gone astray): no cell to read. NaN tells the solver
  // the point cannot be evaluated; clamping it would index with floor(NaN).
  if (!std::isfinite(u) || !std::isfinite(v) || g.rows <= 0 || g.cols <= 0) {
    if (gradient) gradient->setZero();
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double uc = std::clamp(u, 0.0, std::max(0.0, g.cols - 1.0)), vc = std::clamp(v, 0.0, std::max(0.0, g.rows - 1.0));
  const int c0 = std::min(static_cast<int>(std::floor(uc)), std::max(0, g.cols - 2));
  const int r0 = std::min(static_cast<int>(std::floor(vc)), std::max(0, g.rows - 2));
  const int c1 = std::min(c0 + 1, g.cols - 1), r1 = std::min(r0 + 1, g.rows - 1);
  const double fx = uc - c0, fy = vc - r0;
  const double e00 = g.esdf_m[g.index(r0, c0)], e01 = g.esdf_m[g.index(r0, c1)];
  const double e10 = g.esdf_m[g.index(r1, c0)], e11 = g.esdf_m[g.index(r1, c1)];
  double e = (1 - fy) * ((1 - fx) * e00 + fx * e01) + fy * ((1 - fx) * e10 + fx * e11);
  Vec2 grad((1 - fy) * (e01 - e00) + fy * (e11 - e10), (1 - fx) * (e10 - e00) + fx * (e11 - e01));
  grad /= res;
  if (u != uc) grad.x() = 0.0;
  if (v != vc) grad.y() = 0.0;
  const Vec2 out(u - uc, v - vc);
  const double outside = std::hypot(out.x(), out.y());  // no overflow for points 1e300 m off
  if (outside > 0.0) {  // beyond the grid: keep falling with the distance to it
    e -= res * outside;
    grad -= out / outside;
  }
  if (gradient) *gradient = grad;
  return e;
}

}  // namespace planemap::runtime
