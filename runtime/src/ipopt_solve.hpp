#pragma once
// Ipopt on an MsProblem: the exact (or limited-memory) Hessian, constraints held by Ipopt
// itself (no penalty or augmented Lagrangian needed), the KKT systems by the condensed solver,
// the stop condition (deadline, cancel) checked every iteration and while waiting for MUMPS.
#include <chrono>
#include <string>
#include <vector>

#include "planemap/runtime/condensed_kkt.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/plan_stop.hpp"

namespace planemap::runtime {

struct IpoptOutcome {
  bool solved = false;      ///< converged (to tol, or to the acceptable level)
  /// kTimedOut or kCancelled when the stop condition ended the solve (at an iteration, or while
  /// waiting for the MUMPS lock); kOk otherwise.
  PlanStatus stopped = PlanStatus::kOk;
  bool stopped_at_mumps_lock = false;  ///< the stop came while waiting for the MUMPS lock
  std::string message;      ///< Ipopt's return status in words
  int iterations = 0;
  double objective = 0.0;
  double max_constraint_violation = 0.0;  ///< Ipopt's unscaled primal infeasibility
  std::vector<double> x;                  ///< the last iterate
  std::vector<double> z_l, z_u, lambda;   ///< its bound and constraint multipliers
  KktSolverStats kkt;  ///< what the condensed KKT solver did (zero with condensed_kkt off)
};

/// Where Ipopt starts: x, and for a warm start the multipliers too (Ipopt's warm-start
/// initialisation then keeps them, with the bounds pushed in only 1e-9).
struct IpoptStart {
  std::vector<double> x;
  bool warm = false;
  std::vector<double> z_l, z_u, lambda;
};

/// Solves from x0. Thread-safe: solves on several threads run at once.
IpoptOutcome solveWithIpopt(const MsProblem& problem, const IpoptStart& start, const OptimizerConfig& config,
                            const PlanStop& stop);

}  // namespace planemap::runtime
