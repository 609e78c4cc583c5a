#include "ipopt_solve.hpp"

#include "condensed_aug_solver.hpp"

#include <algorithm>

#include <IpAlgBuilder.hpp>
#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <IpTNLPAdapter.hpp>
#include <IpoptConfig.h>

// The vendored Ipopt (runtime/third_party/ipopt), never Debian's 3.11 in /usr/include/coin.
static_assert(IPOPT_VERSION_MAJOR == 3 && IPOPT_VERSION_MINOR == 14, "planemap builds against the vendored Ipopt 3.14");

namespace planemap::runtime {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class MsTnlp : public Ipopt::TNLP {
 public:
  MsTnlp(const MsProblem& problem, const IpoptStart& start, const PlanStop& stop, bool exact_hessian)
      : problem_(problem), start_(start), stop_(stop), exact_hessian_(exact_hessian) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = problem_.numVariables();
    m = problem_.numConstraints();
    nnz_jac = problem_.numJacobianNonzeros();
    nnz_h = exact_hessian_ ? problem_.numHessianNonzeros() : 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    problem_.bounds(xl, xu, gl, gu);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(start_.x.begin(), start_.x.begin() + n, x);
    if (init_z) {
      if (start_.z_l.size() != static_cast<std::size_t>(n) || start_.z_u.size() != static_cast<std::size_t>(n)) return false;
      std::copy(start_.z_l.begin(), start_.z_l.end(), z_l);
      std::copy(start_.z_u.begin(), start_.z_u.end(), z_u);
    }
    if (init_lambda) {
      if (start_.lambda.size() != static_cast<std::size_t>(m)) return false;
      std::copy(start_.lambda.begin(), start_.lambda.end(), lambda);
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = problem_.objective(x, nullptr);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    problem_.objective(x, grad);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    evalConstraints(x);
    std::copy(g_.begin(), g_.end(), g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    if (!values) {
      problem_.jacobianStructure(rows, cols);
      return true;
    }
    evalConstraints(x);
    std::copy(jac_.begin(), jac_.end(), values);
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    if (!values) {
      problem_.hessianStructure(rows, cols);
      return true;
    }
    problem_.hessianValues(x, sigma, lambda, values);
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number inf_pr, Number, Number, Number, Number,
                             Number, Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    last_inf_pr_ = inf_pr;
    stopped_ = stop_.check();
    return stopped_ == PlanStatus::kOk;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_l, const Number* z_u, Index m,
                         const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
    z_l_.assign(z_l, z_l + n);
    z_u_.assign(z_u, z_u + n);
    lambda_.assign(lambda, lambda + m);
    objective_ = obj;
  }

  /// The constraint values and Jacobian at x, computed together (every row's gradient comes
  /// with its value) and kept until Ipopt asks at another point: it asks for both at each.
  void evalConstraints(const Number* x) {
    const std::size_t n = static_cast<std::size_t>(problem_.numVariables());
    if (!at_x_.empty() && std::equal(x, x + n, at_x_.begin())) return;
    at_x_.assign(x, x + n);
    g_.resize(static_cast<std::size_t>(problem_.numConstraints()));
    jac_.resize(static_cast<std::size_t>(problem_.numJacobianNonzeros()));
    problem_.constraints(x, g_.data(), jac_.data());
  }

  const MsProblem& problem_;
  const IpoptStart& start_;
  const PlanStop& stop_;
  bool exact_hessian_;
  std::vector<double> x_, z_l_, z_u_, lambda_;
  double objective_ = 0.0;
  int iterations_ = 0;
  double last_inf_pr_ = 0.0;
  PlanStatus stopped_ = PlanStatus::kOk;
  std::vector<double> at_x_, g_, jac_;  // evalConstraints' point and results
};

const char* describe(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to the acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "the constraints cannot all be met (Ipopt: infeasible problem)";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "search direction became too small";
    case Ipopt::Diverging_Iterates: return "iterates diverged";
    case Ipopt::User_Requested_Stop: return "stopped at the deadline or cancelled";
    case Ipopt::Maximum_Iterations_Exceeded: return "iteration limit reached";
    case Ipopt::Maximum_CpuTime_Exceeded: return "CPU time limit reached";
    case Ipopt::Restoration_Failed: return "restoration phase failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Invalid_Number_Detected: return "a non-finite number was computed";
    default: return "Ipopt failed";
  }
}

}  // namespace

IpoptOutcome solveWithIpopt(const MsProblem& problem, const IpoptStart& start, const OptimizerConfig& config,
                            const PlanStop& stop) {
  IpoptOutcome out;
  PlanStatus mumps_wait = PlanStatus::kOk;  // set when the stop came while waiting for the MUMPS lock
  Ipopt::SmartPtr<MsTnlp> nlp = new MsTnlp(problem, start, stop, config.exact_hessian);
  // No lock: Ipopt 3.14 is thread-safe as long as no Ipopt object is shared between threads
  // (each solve has its own application, NLP and solvers), and it serialises its calls into
  // the sequential MUMPS (the fallback, or the solver with condensed_kkt off) itself, with a
  // mutex of its own that cannot be waited on with a deadline. The condensed solver takes
  // MumpsLock (mumps_lock.hpp: it gives up at the deadline or a cancel) before each of its
  // MUMPS calls, so a thread waits there and sees its stop condition; with condensed_kkt off
  // Ipopt's mutex is the only one.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", config.print_ipopt ? 5 : 0);
  app->Options()->SetStringValue("hessian_approximation", config.exact_hessian ? "exact" : "limited-memory");
  app->Options()->SetIntegerValue("limited_memory_max_history", config.lbfgs_history);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // The adaptive barrier throughout: its fall-back to fixed-μ phases solves each barrier problem
  // to tolerance, which the convexified Hessian (a modified Newton step) does only linearly, so
  // from a near-feasible start it idled at μ ≈ 0.1 for a hundred iterations. Over 55 queries
  // (every named query, goal yaws and goals moved, corridors, garages of 1 to 6 storeys):
  // 1641 iterations in all, at most 75, none failing, against 2262, 308 and 4 that ended with
  // a limit crossed at 50 Hz (docs/runtime.md).
  app->Options()->SetStringValue("adaptive_mu_globalization", "never-monotone-mode");
  app->Options()->SetNumericValue("tol", config.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", config.constraint_tolerance);
  // Stop early once a few iterates in a row are feasible (0.1 mm on the shooting equalities,
  // normalised constraints to 1e-4) and barely change the objective: the dual infeasibility
  // of this nonconvex problem creeps down slowly while the trajectory no longer changes.
  app->Options()->SetNumericValue("acceptable_tol", 1e10);
  app->Options()->SetNumericValue("acceptable_constr_viol_tol", 1e-4);
  app->Options()->SetNumericValue("acceptable_obj_change_tol", config.stall_objective_change);
  app->Options()->SetIntegerValue("acceptable_iter", config.stall_iterations);
  app->Options()->SetIntegerValue("max_iter", config.max_iterations);
  // MUMPS factorises the KKT matrix once per iteration and solves with it two or three times
  // (the adaptive barrier's affine and centring steps); on these small, well-scaled systems
  // its own scaling pass and Ipopt's iterative-refinement solve cost 26 % of all instructions
  // (callgrind on multilayer low_to_high: 1.49 G -> 1.11 G) and change no iterate that matters.
  app->Options()->SetIntegerValue("mumps_scaling", 0);
  app->Options()->SetIntegerValue("min_refinement_steps", 0);
  if (start.warm) {
    // The previous solution shifted to the new start, its multipliers kept: start at a small
    // barrier parameter and keep the point where it is (Ipopt otherwise pushes it 1e-2 into
    // the bounds and resets the multipliers, which undoes most of what the warm start brings).
    app->Options()->SetStringValue("warm_start_init_point", "yes");
    app->Options()->SetNumericValue("warm_start_bound_push", 1e-9);
    app->Options()->SetNumericValue("warm_start_bound_frac", 1e-9);
    app->Options()->SetNumericValue("warm_start_slack_bound_push", 1e-9);
    app->Options()->SetNumericValue("warm_start_slack_bound_frac", 1e-9);
    app->Options()->SetNumericValue("warm_start_mult_bound_push", 1e-9);
    app->Options()->SetNumericValue("mu_init", config.warm_mu_init);
    // It starts from a converged solution: two stalled feasible iterates in a row show that it
    // has settled (the third that a cold solve waits for was the replan's median iteration, and
    // 1 in 4 of its instructions on multilayer low_to_high; docs/runtime.md).
    app->Options()->SetIntegerValue("acceptable_iter", config.warm_stall_iterations);
    // Near a converged solution the adaptive barrier's quality-function search for μ (a
    // golden-section search with extra solves, every iteration) costs more than it brings: with
    // μ held at warm_mu_init the 60 replans at 10 Hz along multilayer low_to_high take 2
    // iterations at the median instead of 3 (docs/runtime.md).
    if (config.warm_monotone_barrier) app->Options()->SetStringValue("mu_strategy", "monotone");
  }
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    out.message = "Ipopt did not initialise";
    return out;
  }
  Ipopt::ApplicationReturnStatus status;
  if (config.condensed_kkt) {
    // The KKT systems by the condensed pivot-free LDLᵀ in the trajectory's time order
    // (condensed_aug_solver.hpp), MUMPS where it cannot; no residual checks of Ipopt's own
    // (the solver refines and checks its solves).
    app->Options()->SetStringValue("linear_solver", "custom");
    app->Options()->SetStringValue("fast_step_computation", "yes");
    std::vector<double> keys(static_cast<std::size_t>(problem.numVariables()));
    for (int i = 0; i < problem.numVariables(); ++i) keys[static_cast<std::size_t>(i)] = problem.orderKey(i);
    CondensedKktConfig kkt;
    kkt.pivot_tolerance = config.kkt_pivot_tolerance;
    Ipopt::SmartPtr<CondensedAugSystemSolver> solver =
        new CondensedAugSystemSolver(std::move(keys), kkt, &out.kkt, &stop, &mumps_wait);
    Ipopt::SmartPtr<Ipopt::TNLPAdapter> adapter = new Ipopt::TNLPAdapter(GetRawPtr(nlp), ConstPtr(app->Jnlst()));
    solver->setAdapter(GetRawPtr(adapter));
    Ipopt::SmartPtr<Ipopt::AlgorithmBuilder> builder = new Ipopt::AlgorithmBuilder(GetRawPtr(solver), "condensed");
    status = app->OptimizeNLP(GetRawPtr(adapter), builder);
  } else {
    status = app->OptimizeTNLP(nlp);
  }
  out.solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  out.stopped = nlp->stopped_ != PlanStatus::kOk ? nlp->stopped_ : mumps_wait;
  out.stopped_at_mumps_lock = mumps_wait != PlanStatus::kOk;  // the wait for it is where the time went
  out.message = describe(status);
  out.iterations = nlp->iterations_;
  out.objective = nlp->objective_;
  out.max_constraint_violation = nlp->last_inf_pr_;
  out.x = nlp->x_.empty() ? start.x : nlp->x_;
  out.z_l = nlp->z_l_;
  out.z_u = nlp->z_u_;
  out.lambda = nlp->lambda_;
  return out;
}

}  // namespace planemap::runtime
