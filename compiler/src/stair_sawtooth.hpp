#pragma once
// The shape test of a stair flight (stage 3b): a flight's points, seen in the plane fitted
// through them, lie on a sawtooth (each tread falls below the plane as the plane climbs past
// it, each riser climbs back), a ramp's or a wall's do not. Pure geometry, no point cloud.
#include <cstddef>
#include <vector>

namespace planemap::compiler::detail {

/// A point in a flight's plane: `along` its ascent [m], `off` the plane along its normal [m].
struct PlaneOffset {
  double along = 0.0;
  double off = 0.0;
};

/// The staircase that best explains the offsets, and how much better than the plane alone.
struct SawtoothFit {
  double run_m = 0.0;         ///< tread depth (horizontal) of the best staircase [m], 0 if none was tried
  double rise_m = 0.0;        ///< its riser height [m]
  double plane_cost = 0.0;    ///< mean truncated squared offset from the plane [m^2]
  double stair_cost = 0.0;    ///< the same from the best staircase [m^2]
  double phase_m = 0.0;       ///< where along the plane its steps start [m]
  double tilt_rad = 0.0;      ///< fitSawtoothTilted: the plane turned by this about its lateral axis (inclination + tilt) ...
  double shift_m = 0.0;       ///< ... and moved this far along its turned normal [m]
  /// stair_cost / plane_cost: near 1 for a plane's points, well under 1 for a flight's.
  double ratio() const { return plane_cost > 0.0 ? stair_cost / plane_cost : 1.0; }
};

/// Fits staircases of inclination `inclination_rad` (risers min_rise_m to max_rise_m, treads
/// min_run_m to max_run_m deep) to the offsets: every run on a 1 % grid, 24 phases each. The
/// cost of a point is min(residual^2, truncate_m^2), so stray points (rails, a wall's strip)
/// count once and no more. Offsets beyond max_points are thinned evenly.
SawtoothFit fitSawtooth(const std::vector<PlaneOffset>& points, double inclination_rad, double min_rise_m,
                        double max_rise_m, double min_run_m, double max_run_m, double truncate_m,
                        std::size_t max_points = 2000);

/// The residual of one offset from the fitted staircase (after the fit's tilt and shift).
double sawtoothResidual(const SawtoothFit& fit, double inclination_rad, const PlaneOffset& p);

/// fitSawtooth over planes turned about their lateral axis by up to max_tilt_rad (in steps of
/// tilt_step_rad) and moved along their normal by up to max_shift_m (steps of shift_step_m):
/// a plane fitted to a flight and some of what stands beside it is a few degrees off, and the
/// sawtooth shows only in the flight's own plane. Returns the fit of least stair cost, its
/// plane cost measured in the same plane.
SawtoothFit fitSawtoothTilted(const std::vector<PlaneOffset>& points, double inclination_rad, double min_rise_m,
                              double max_rise_m, double min_run_m, double max_run_m, double truncate_m,
                              double max_tilt_rad, double tilt_step_rad, double max_shift_m, double shift_step_m,
                              std::size_t max_points = 250);

}  // namespace planemap::compiler::detail
