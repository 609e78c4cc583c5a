#pragma once
// Ipopt on an MsProblem: the exact (or limited-memory) Hessian, constraints held by Ipopt
// itself (no penalty or augmented Lagrangian needed), the KKT systems by the condensed solver,
// a wall-clock deadline checked every iteration.
#include <chrono>
#include <string>
#include <vector>

#include "planemap/runtime/condensed_kkt.hpp"
#include "planemap/runtime/ms_problem.hpp"

namespace planemap::runtime {

struct IpoptOutcome {
  bool solved = false;      ///< converged (to tol, or to the acceptable level)
  bool timed_out = false;   ///< stopped by the deadline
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
                            std::chrono::steady_clock::time_point deadline);

}  // namespace planemap::runtime
