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
  std::vector<double> x;
  KktSolverStats kkt;  ///< what the condensed KKT solver did (zero with condensed_kkt off)
};

/// Solves from x0. Thread-safe: solves on several threads run at once.
IpoptOutcome solveWithIpopt(const MsProblem& problem, const std::vector<double>& x0, const OptimizerConfig& config,
                            std::chrono::steady_clock::time_point deadline);

}  // namespace planemap::runtime
