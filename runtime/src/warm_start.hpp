#pragma once
// Warm-started replanning: the previous plan's NLP solution, primal and multipliers, shifted to
// a new start on its trajectory. The remaining route keeps the previous plane sequence from the
// start's plane on and the previous segments from the start's on: the segment the start falls in
// is cut there (merged into the next when too little of it is left), the ones before dropped;
// every variable and multiplier of what remains is carried over, knot by knot, segment by
// segment and row by row.
#include <memory>
#include <vector>

#include "ipopt_solve.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/planner.hpp"

namespace planemap::runtime {

struct WarmStart {
  const Map* map = nullptr;                  ///< the map the solution is for
  std::shared_ptr<const MsProblem> problem;  ///< what was solved
  std::vector<double> x, z_l, z_u, lambda;   ///< its solution
  Pose goal;                                 ///< the query's goal
};

/// The new start: its state and where it falls on the previous trajectory.
struct ShiftedStart {
  double t0 = 0.0;               ///< time on the previous trajectory [s]
  Vec2 xy = Vec2::Zero();        ///< in the plane frame of the plane it is on [m]
  double theta = 0.0;            ///< θ, unwrapped next to the previous trajectory's there
  double omega = 0.0, v = 0.0;   ///< [rad/s], [m/s]
};

/// How the old problem maps onto the new one.
struct Shift {
  int first_part = 0;      ///< the old part the new route starts in
  int first_segment = 0;   ///< the old segment cut at t0
  int merged = 0;          ///< 1 when the next old segment is merged into the cut one
  double duration = 0.0;   ///< the new first segment's duration [s]
  double arc_at_t0 = 0.0;  ///< the old arc length at t0 (the new one starts at 0) [m]
  double theta_acc = 0.0, arc_acc = 0.0;  ///< θ̈ and s̈ of the old trajectory at t0
};

/// The spec of the remaining route; false when t0 is not on the trajectory.
bool shiftSpec(const WarmStart& w, const ShiftedStart& start, double min_segment_duration_s, MsProblemSpec* spec,
               Shift* shift);

/// The starting point of `fresh` (the problem of the shifted spec): the old solution carried over.
IpoptStart shiftedPoint(const WarmStart& w, const Shift& shift, const ShiftedStart& start, const MsProblem& fresh);

}  // namespace planemap::runtime
