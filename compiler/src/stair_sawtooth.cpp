#include "stair_sawtooth.hpp"

#include <algorithm>
#include <cmath>

namespace planemap::compiler::detail {
namespace {

/// Every k-th offset, so that at most max_points remain.
std::vector<PlaneOffset> thinned(const std::vector<PlaneOffset>& points, std::size_t max_points) {
  const std::size_t stride = std::max<std::size_t>(1, (points.size() + max_points - 1) / std::max<std::size_t>(1, max_points));
  std::vector<PlaneOffset> out;
  for (std::size_t k = 0; k < points.size(); k += stride) out.push_back(points[k]);
  return out;
}

/// The staircase's offset from its plane at `along`: a step is `period` long in the plane, its
/// tread the first `tread_share` of it (the offset falls from +peak/2 to -peak/2), its riser the
/// rest (it climbs back).
double sawtoothOffset(double along, double phase, double period, double tread_share, double peak) {
  double u = (along - phase) / period;
  u -= std::floor(u);
  return u < tread_share ? peak * (0.5 - u / tread_share) : peak * (-0.5 + (u - tread_share) / (1.0 - tread_share));
}

}  // namespace

SawtoothFit fitSawtooth(const std::vector<PlaneOffset>& points, double inclination_rad, double min_rise_m,
                        double max_rise_m, double min_run_m, double max_run_m, double truncate_m,
                        std::size_t max_points) {
  SawtoothFit fit;
  if (points.empty()) return fit;
  const std::vector<PlaneOffset> pts = thinned(points, max_points);
  const double t2 = truncate_m * truncate_m;
  const double n = static_cast<double>(pts.size());
  for (const PlaneOffset& p : pts) fit.plane_cost += std::min(p.off * p.off, t2);
  fit.plane_cost /= n;
  fit.stair_cost = fit.plane_cost;
  const double tan_t = std::tan(inclination_rad), cos_t = std::cos(inclination_rad), sin_t = std::sin(inclination_rad);
  if (!(tan_t > 1e-3) || !(cos_t > 1e-3)) return fit;
  // Runs whose rise (run x tan) is a riser's.
  const double run_lo = std::max(min_run_m, min_rise_m / tan_t), run_hi = std::min(max_run_m, max_rise_m / tan_t);
  if (!(run_lo > 0.0) || run_hi < run_lo) return fit;
  // In the plane a step is L = run / cos long: its tread takes cos^2 of it (the offset falls by
  // P = run sin), its riser sin^2 (the offset climbs back by P).
  const double tread_share = cos_t * cos_t;
  constexpr int kPhases = 24;
  for (double run = run_lo; run <= run_hi * (1.0 + 1e-9); run *= 1.01) {
    const double period = run / cos_t, peak = run * sin_t;
    for (int k = 0; k < kPhases; ++k) {
      const double phase = period * k / kPhases;
      double cost = 0.0;
      for (const PlaneOffset& p : pts) {
        const double r = p.off - sawtoothOffset(p.along, phase, period, tread_share, peak);
        cost += std::min(r * r, t2);
      }
      cost /= n;
      if (cost < fit.stair_cost) {
        fit.stair_cost = cost;
        fit.phase_m = phase;
        fit.run_m = run;
        fit.rise_m = run * tan_t;
      }
    }
  }
  return fit;
}

namespace {

PlaneOffset turned(const PlaneOffset& p, double tilt, double shift) {
  const double c = std::cos(tilt), s = std::sin(tilt);
  return {p.along * c + p.off * s, p.off * c - p.along * s - shift};
}

}  // namespace

double sawtoothResidual(const SawtoothFit& fit, double inclination_rad, const PlaneOffset& point) {
  const PlaneOffset p = turned(point, fit.tilt_rad, fit.shift_m);
  if (fit.run_m <= 0.0) return p.off;
  const double theta = inclination_rad + fit.tilt_rad;
  const double cos_t = std::cos(theta), sin_t = std::sin(theta), tread_share = cos_t * cos_t;
  return p.off - sawtoothOffset(p.along, fit.phase_m, fit.run_m / cos_t, tread_share, fit.run_m * sin_t);
}

SawtoothFit fitSawtoothTilted(const std::vector<PlaneOffset>& points, double inclination_rad, double min_rise_m,
                              double max_rise_m, double min_run_m, double max_run_m, double truncate_m,
                              double max_tilt_rad, double tilt_step_rad, double max_shift_m, double shift_step_m,
                              std::size_t max_points) {
  const std::vector<PlaneOffset> pts = thinned(points, max_points);
  SawtoothFit best;
  bool have = false;
  const int nt = tilt_step_rad > 0.0 ? static_cast<int>(std::floor(max_tilt_rad / tilt_step_rad + 1e-9)) : 0;
  const int ns = shift_step_m > 0.0 ? static_cast<int>(std::floor(max_shift_m / shift_step_m + 1e-9)) : 0;
  std::vector<PlaneOffset> moved(pts.size());
  for (int it = -nt; it <= nt; ++it) {
    for (int is = -ns; is <= ns; ++is) {
      const double tilt = it * tilt_step_rad, shift = is * shift_step_m;
      for (std::size_t k = 0; k < pts.size(); ++k) moved[k] = turned(pts[k], tilt, shift);
      SawtoothFit f = fitSawtooth(moved, inclination_rad + tilt, min_rise_m, max_rise_m, min_run_m, max_run_m, truncate_m,
                                  moved.size());
      if (!have || f.stair_cost < best.stair_cost) {
        f.tilt_rad = tilt;
        f.shift_m = shift;
        best = f;
        have = true;
      }
    }
  }
  return best;
}

}  // namespace planemap::compiler::detail
