#pragma once
// Ipopt's augmented system solved by CondensedKkt: an Ipopt::AugSystemSolver that sees the
// blocks W, D_x, D_s, J_c, J_d and the δ's apart, condenses the slack and inequality rows and
// factorises the rest without pivoting in the trajectory's time order. Where that factorisation
// fails (a zero pivot: the matrix needs pivoting or is singular) or a solve stays inaccurate
// after refinement, that matrix goes to MUMPS (Ipopt's own augmented-system solver), which then
// also answers Ipopt's inertia and singularity questions for it; the next matrix is tried again.
// Every MUMPS call is made holding MumpsLock (mumps_lock.hpp): a solve whose stop condition
// says stop while it waits for that lock fails the step (Ipopt then ends the solve) and says
// why in *waited_out.
#include <IpAugSystemSolver.hpp>
#include <IpStdAugSystemSolver.hpp>
#include <IpTNLPAdapter.hpp>

#include <string>
#include <vector>

#include "planemap/runtime/condensed_kkt.hpp"
#include "planemap/runtime/plan_stop.hpp"

namespace planemap::runtime {

class CondensedAugSystemSolver : public Ipopt::AugSystemSolver {
 public:
  /// order_key: the elimination key of each TNLP variable (MsProblem::orderKey); the adapter
  /// maps Ipopt's variables to them (set before the solve). stats, stop and waited_out may be
  /// null (no stop: the lock is waited for as long as it takes).
  CondensedAugSystemSolver(std::vector<double> order_key, const CondensedKktConfig& config, KktSolverStats* stats,
                           const PlanStop* stop = nullptr, PlanStatus* waited_out = nullptr);
  /// Releases the MUMPS fallback holding MumpsLock (MUMPS' own clean-up takes Ipopt's mutex).
  ~CondensedAugSystemSolver() override;
  void setAdapter(const Ipopt::TNLPAdapter* adapter) { adapter_ = adapter; }

  bool InitializeImpl(const Ipopt::OptionsList& options, const std::string& prefix) override;
  Ipopt::ESymSolverStatus MultiSolve(const Ipopt::SymMatrix* W, Ipopt::Number W_factor, const Ipopt::Vector* D_x,
                                     Ipopt::Number delta_x, const Ipopt::Vector* D_s, Ipopt::Number delta_s,
                                     const Ipopt::Matrix* J_c, const Ipopt::Vector* D_c, Ipopt::Number delta_c,
                                     const Ipopt::Matrix* J_d, const Ipopt::Vector* D_d, Ipopt::Number delta_d,
                                     std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs_xV,
                                     std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs_sV,
                                     std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs_cV,
                                     std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs_dV,
                                     std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& sol_xV,
                                     std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& sol_sV,
                                     std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& sol_cV,
                                     std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& sol_dV, bool check_NegEVals,
                                     Ipopt::Index numberOfNegEVals) override;
  Ipopt::Index NumberOfNegEVals() const override;
  bool ProvidesInertia() const override { return true; }
  bool IncreaseQuality() override;

 private:
  struct Tags {  // what the current factor was made from
    Ipopt::TaggedObject::Tag w = 0, d_x = 0, d_s = 0, j_c = 0, d_c = 0, j_d = 0, d_d = 0;
    double w_factor = -1, delta_x = -1, delta_s = -1, delta_c = -1, delta_d = -1;
    bool operator==(const Tags& o) const;
  };
  bool ensurePattern(const Ipopt::SymMatrix* W, Ipopt::Number W_factor, const Ipopt::Matrix& J_c,
                     const Ipopt::Matrix& J_d, Ipopt::Index n);
  Ipopt::StdAugSystemSolver& fallback();

  std::vector<double> order_key_;
  CondensedKkt kkt_;
  KktSolverStats* stats_;
  KktSolverStats own_stats_;
  PlanStop no_stop_;
  const PlanStop* stop_;
  PlanStatus own_waited_out_ = PlanStatus::kOk;
  PlanStatus* waited_out_;
  const Ipopt::TNLPAdapter* adapter_ = nullptr;
  const Ipopt::OptionsList* options_ = nullptr;
  std::string prefix_;
  Ipopt::SmartPtr<Ipopt::StdAugSystemSolver> fallback_;

  // The pattern the factor was analysed for: the spaces of W (null when W_factor is 0), J_c, J_d.
  const void* w_space_ = nullptr;
  const void* jc_space_ = nullptr;
  const void* jd_space_ = nullptr;
  bool analysed_ = false;
  bool pattern_has_w_ = false;
  Ipopt::Index w_nnz_ = 0, jc_nnz_ = 0, jd_nnz_ = 0;
  Tags tags_;
  bool factored_ = false;     // the condensed factor of the tagged matrix is valid
  bool on_fallback_ = false;  // the tagged matrix is MUMPS's
  int neg_ = 0;
  std::vector<double> w_, jc_, jd_, dx_, ds_, dc_, dd_;
  std::vector<double> rx_, rs_, rc_, rd_, sx_, ss_, sc_, sd_;
};

}  // namespace planemap::runtime
