#include "condensed_aug_solver.hpp"

#include "mumps_lock.hpp"

#include <IpAlgBuilder.hpp>
#include <IpTripletHelper.hpp>

#include <utility>

namespace planemap::runtime {

using Ipopt::Index;
using Ipopt::Number;
using Ipopt::SmartPtr;
using Ipopt::TripletHelper;

namespace {

Ipopt::TaggedObject::Tag tagOf(const Ipopt::TaggedObject* o) { return o ? o->GetTag() : 0; }

/// Triplets of a matrix, 0-based.
void pattern(const Ipopt::Matrix& m, Index nnz, std::vector<int>* rows, std::vector<int>* cols) {
  rows->resize(static_cast<std::size_t>(nnz));
  cols->resize(static_cast<std::size_t>(nnz));
  if (nnz == 0) return;
  TripletHelper::FillRowCol(nnz, m, rows->data(), cols->data());
  for (int& r : *rows) --r;
  for (int& c : *cols) --c;
}

/// A vector's values, or null when the vector is.
const double* valuesOf(const Ipopt::Vector* v, std::vector<double>* buffer) {
  if (!v) return nullptr;
  buffer->resize(static_cast<std::size_t>(v->Dim()));
  TripletHelper::FillValuesFromVector(v->Dim(), *v, buffer->data());
  return buffer->data();
}

}  // namespace

bool CondensedAugSystemSolver::Tags::operator==(const Tags& o) const {
  return w == o.w && d_x == o.d_x && d_s == o.d_s && j_c == o.j_c && d_c == o.d_c && j_d == o.j_d && d_d == o.d_d &&
         w_factor == o.w_factor && delta_x == o.delta_x && delta_s == o.delta_s && delta_c == o.delta_c &&
         delta_d == o.delta_d;
}

CondensedAugSystemSolver::CondensedAugSystemSolver(std::vector<double> order_key, const CondensedKktConfig& config,
                                                   KktSolverStats* stats, const PlanStop* stop, PlanStatus* waited_out)
    : order_key_(std::move(order_key)),
      kkt_(config),
      stats_(stats ? stats : &own_stats_),
      stop_(stop ? stop : &no_stop_),
      waited_out_(waited_out ? waited_out : &own_waited_out_) {}

CondensedAugSystemSolver::~CondensedAugSystemSolver() {
  if (!IsValid(fallback_)) return;
  const MumpsLock lock(no_stop_);
  fallback_ = static_cast<Ipopt::StdAugSystemSolver*>(nullptr);
}

bool CondensedAugSystemSolver::InitializeImpl(const Ipopt::OptionsList& options, const std::string& prefix) {
  options_ = &options;
  prefix_ = prefix;
  if (IsValid(fallback_)) return fallback_->Initialize(Jnlst(), IpNLP(), IpData(), IpCq(), options, prefix);
  return true;
}

Ipopt::StdAugSystemSolver& CondensedAugSystemSolver::fallback() {
  if (!IsValid(fallback_)) {
    Ipopt::OptionsList mumps(*options_);
    mumps.SetStringValue("linear_solver", "mumps");
    Ipopt::AlgorithmBuilder builder;
    SmartPtr<Ipopt::SymLinearSolver> linear = builder.SymLinearSolverFactory(Jnlst(), mumps, prefix_);
    fallback_ = new Ipopt::StdAugSystemSolver(*linear);
    fallback_->Initialize(Jnlst(), IpNLP(), IpData(), IpCq(), mumps, prefix_);
  }
  return *fallback_;
}

bool CondensedAugSystemSolver::ensurePattern(const Ipopt::SymMatrix* W, Number W_factor, const Ipopt::Matrix& J_c,
                                             const Ipopt::Matrix& J_d, Index n) {
  const Index w_nnz = W && W_factor != 0.0 ? TripletHelper::GetNumberEntries(*W) : 0;
  const void* w_space = w_nnz > 0 ? static_cast<const void*>(GetRawPtr(W->OwnerSpace())) : nullptr;
  const void* jc_space = GetRawPtr(J_c.OwnerSpace());
  const void* jd_space = GetRawPtr(J_d.OwnerSpace());
  const bool w_fits = !w_space || (pattern_has_w_ && w_space == w_space_ && w_nnz == w_nnz_);
  if (analysed_ && jc_space == jc_space_ && jd_space == jd_space_ && w_fits) return w_space != nullptr;
  if (analysed_ && jc_space == jc_space_ && jd_space == jd_space_) {
    // W's pattern is new (W is zero in Ipopt's first systems): its entries usually lie within
    // the envelope the Jacobian's rows already span (a segment's Hessian block couples what its
    // constraint rows do), and then no new analysis is needed.
    std::vector<int> rows, cols;
    pattern(*W, w_nnz, &rows, &cols);
    if (kkt_.setW(rows, cols)) {
      pattern_has_w_ = true;
      w_space_ = w_space;
      w_nnz_ = w_nnz;
      factored_ = false;
      tags_ = Tags{};
      return true;
    }
  }
  KktPattern p;
  p.n = n;
  p.m_c = J_c.NRows();
  p.m_d = J_d.NRows();
  if (w_space) pattern(*W, w_nnz, &p.w_row, &p.w_col);
  jc_nnz_ = TripletHelper::GetNumberEntries(J_c);
  jd_nnz_ = TripletHelper::GetNumberEntries(J_d);
  pattern(J_c, jc_nnz_, &p.jc_row, &p.jc_col);
  pattern(J_d, jd_nnz_, &p.jd_row, &p.jd_col);
  // Ipopt's variables are the TNLP's without the fixed ones, in the same order.
  if (adapter_ && !order_key_.empty()) {
    SmartPtr<const Ipopt::ExpansionMatrix> full, xl, xu, pc, pd;
    adapter_->GetPermutationMatrices(full, xl, xu, pc, pd);
    p.order_key.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
      const Index f = IsValid(full) ? full->ExpandedPosIndices()[i] : i;
      p.order_key[static_cast<std::size_t>(i)] = order_key_.at(static_cast<std::size_t>(f));
    }
  }
  kkt_.analyse(p);
  analysed_ = true;
  pattern_has_w_ = w_space != nullptr;
  w_space_ = w_space;
  w_nnz_ = w_nnz;
  jc_space_ = jc_space;
  jd_space_ = jd_space;
  factored_ = false;
  tags_ = Tags{};
  return w_space != nullptr;
}

Ipopt::ESymSolverStatus CondensedAugSystemSolver::MultiSolve(
    const Ipopt::SymMatrix* W, Number W_factor, const Ipopt::Vector* D_x, Number delta_x, const Ipopt::Vector* D_s,
    Number delta_s, const Ipopt::Matrix* J_c, const Ipopt::Vector* D_c, Number delta_c, const Ipopt::Matrix* J_d,
    const Ipopt::Vector* D_d, Number delta_d, std::vector<SmartPtr<const Ipopt::Vector>>& rhs_xV,
    std::vector<SmartPtr<const Ipopt::Vector>>& rhs_sV, std::vector<SmartPtr<const Ipopt::Vector>>& rhs_cV,
    std::vector<SmartPtr<const Ipopt::Vector>>& rhs_dV, std::vector<SmartPtr<Ipopt::Vector>>& sol_xV,
    std::vector<SmartPtr<Ipopt::Vector>>& sol_sV, std::vector<SmartPtr<Ipopt::Vector>>& sol_cV,
    std::vector<SmartPtr<Ipopt::Vector>>& sol_dV, bool check_NegEVals, Index numberOfNegEVals) {
  auto delegate = [&]() {
    const MumpsLock lock(*stop_);
    if (!lock.owns()) {
      *waited_out_ = lock.stopped();
      return Ipopt::SYMSOLVER_FATAL_ERROR;
    }
    return fallback().MultiSolve(W, W_factor, D_x, delta_x, D_s, delta_s, J_c, D_c, delta_c, J_d, D_d, delta_d, rhs_xV,
                                 rhs_sV, rhs_cV, rhs_dV, sol_xV, sol_sV, sol_cV, sol_dV, check_NegEVals,
                                 numberOfNegEVals);
  };
  if (!J_c || !J_d || rhs_xV.empty()) return delegate();
  const bool with_w = ensurePattern(W, W_factor, *J_c, *J_d, rhs_xV[0]->Dim());
  Tags now;
  now.w = with_w ? tagOf(W) : 0;
  now.w_factor = with_w ? W_factor : 0.0;
  now.d_x = tagOf(D_x), now.d_s = tagOf(D_s), now.j_c = tagOf(J_c), now.d_c = tagOf(D_c), now.j_d = tagOf(J_d),
  now.d_d = tagOf(D_d);
  now.delta_x = delta_x, now.delta_s = delta_s, now.delta_c = delta_c, now.delta_d = delta_d;
  if (!(now == tags_) || (!factored_ && !on_fallback_)) {
    tags_ = now;
    KktValues v;
    if (with_w) {
      w_.resize(static_cast<std::size_t>(w_nnz_));
      TripletHelper::FillValues(w_nnz_, *W, w_.data());
      v.w = w_.data();
      v.w_factor = W_factor;
    }
    jc_.resize(static_cast<std::size_t>(jc_nnz_));
    jd_.resize(static_cast<std::size_t>(jd_nnz_));
    if (jc_nnz_ > 0) TripletHelper::FillValues(jc_nnz_, *J_c, jc_.data());
    if (jd_nnz_ > 0) TripletHelper::FillValues(jd_nnz_, *J_d, jd_.data());
    v.jc = jc_.data(), v.jd = jd_.data();
    v.d_x = valuesOf(D_x, &dx_), v.d_s = valuesOf(D_s, &ds_), v.d_c = valuesOf(D_c, &dc_), v.d_d = valuesOf(D_d, &dd_);
    v.delta_x = delta_x, v.delta_s = delta_s, v.delta_c = delta_c, v.delta_d = delta_d;
    factored_ = kkt_.factor(v) == CondensedKkt::Factor::kOk;
    on_fallback_ = !factored_;
    if (factored_) {
      ++stats_->condensed_factorizations;
      neg_ = kkt_.negativeEigenvalues();
    } else {
      ++stats_->fallback_factorizations;
    }
  }
  if (on_fallback_) return delegate();
  if (check_NegEVals && neg_ != numberOfNegEVals) return Ipopt::SYMSOLVER_WRONG_INERTIA;
  for (std::size_t i = 0; i < rhs_xV.size(); ++i) {
    valuesOf(GetRawPtr(rhs_xV[i]), &rx_), valuesOf(GetRawPtr(rhs_sV[i]), &rs_);
    valuesOf(GetRawPtr(rhs_cV[i]), &rc_), valuesOf(GetRawPtr(rhs_dV[i]), &rd_);
    sx_.resize(rx_.size()), ss_.resize(rs_.size()), sc_.resize(rc_.size()), sd_.resize(rd_.size());
    const int refinements = kkt_.refinementSteps();
    const bool accurate = kkt_.solve(rx_.data(), rs_.data(), rc_.data(), rd_.data(), sx_.data(), ss_.data(), sc_.data(), sd_.data());
    ++stats_->solves;
    stats_->refinements += kkt_.refinementSteps() - refinements;
    stats_->max_relative_residual = std::max(stats_->max_relative_residual, kkt_.lastRelativeResidual());
    if (!accurate) {  // this matrix goes to MUMPS, every right-hand side
      on_fallback_ = true;
      ++stats_->fallback_factorizations;
      return delegate();
    }
    TripletHelper::PutValuesInVector(static_cast<Index>(sx_.size()), sx_.data(), *sol_xV[i]);
    TripletHelper::PutValuesInVector(static_cast<Index>(ss_.size()), ss_.data(), *sol_sV[i]);
    TripletHelper::PutValuesInVector(static_cast<Index>(sc_.size()), sc_.data(), *sol_cV[i]);
    TripletHelper::PutValuesInVector(static_cast<Index>(sd_.size()), sd_.data(), *sol_dV[i]);
  }
  return Ipopt::SYMSOLVER_SUCCESS;
}

Index CondensedAugSystemSolver::NumberOfNegEVals() const {
  return on_fallback_ && IsValid(fallback_) ? fallback_->NumberOfNegEVals() : neg_;
}

bool CondensedAugSystemSolver::IncreaseQuality() {
  if (!on_fallback_) {  // the pivot-free factor cannot do better: MUMPS takes this matrix
    on_fallback_ = true;
    ++stats_->fallback_factorizations;
    return true;
  }
  // Without a fallback yet (its factorisation gave up at the MUMPS lock) there is nothing to
  // improve; creating MUMPS here would do so outside the lock.
  if (!IsValid(fallback_)) return false;
  return fallback().IncreaseQuality();
}

}  // namespace planemap::runtime
