// The condensed KKT solver against dense linear algebra: on augmented systems with the
// structure of a real trajectory NLP (its Hessian and Jacobian patterns and values at random
// points, random barrier diagonals over many orders of magnitude), the inertia it reports
// equals the count of negative eigenvalues of the whole augmented matrix and its solution
// equals a dense solve; the cases a pivot-free factorisation cannot do are reported.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <new>
#include <random>

#include "allocation_counter.hpp"
#include "ms_fixture.hpp"
#include "planemap/runtime/condensed_kkt.hpp"
#include "planemap/runtime/ms_problem.hpp"


namespace planemap::runtime {
namespace {

/// An augmented system: pattern and values, in Ipopt's layout (fixed variables removed,
/// equality rows c and inequality rows d apart).
struct System {
  KktPattern pattern;
  std::vector<double> w, jc, jd, d_x, d_s, d_c, d_d;
  KktValues values() const {
    KktValues v;
    v.w = w.data();
    v.d_x = d_x.data();
    v.d_s = d_s.data();
    v.jc = jc.data();
    v.jd = jd.data();
    v.d_c = d_c.empty() ? nullptr : d_c.data();
    v.d_d = d_d.empty() ? nullptr : d_d.data();
    return v;
  }
};

/// The two-plane fixture's NLP at a random point as an augmented system: the Hessian of the
/// Lagrangian with random multipliers, the Jacobian split into equality and inequality rows,
/// barrier diagonals log-uniform in [10^-decades, 10^decades] on the bounded variables and the
/// slacks.
System realSystem(std::mt19937* rng, bool convex = true, double decades = 3.0) {
  planemap::testing::MsFixture f;
  f.config.convex_hessian = convex;
  const MsProblem p(f.map, f.spec, f.limits, f.config);
  const int n_full = p.numVariables(), m = p.numConstraints();
  std::vector<double> xl(static_cast<std::size_t>(n_full)), xu(xl.size()), gl(static_cast<std::size_t>(m)), gu(gl.size());
  p.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  const std::vector<double> x = planemap::testing::randomPoint(p, rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-decades, decades);
  std::vector<double> lambda(static_cast<std::size_t>(m));
  for (double& l : lambda) l = u(*rng);
  // Fixed variables leave the problem; the others keep their order.
  std::vector<int> compressed(static_cast<std::size_t>(n_full), -1);
  System s;
  KktPattern& k = s.pattern;
  for (int i = 0; i < n_full; ++i)
    if (xl[static_cast<std::size_t>(i)] != xu[static_cast<std::size_t>(i)]) {
      compressed[static_cast<std::size_t>(i)] = k.n++;
      const bool bounded = xl[static_cast<std::size_t>(i)] > -1e19 || xu[static_cast<std::size_t>(i)] < 1e19;
      s.d_x.push_back(bounded ? std::pow(10.0, e(*rng)) : 0.0);
      k.order_key.push_back(p.orderKey(i));
    }
  std::vector<int> row_c(static_cast<std::size_t>(m), -1), row_d(static_cast<std::size_t>(m), -1);
  for (int r = 0; r < m; ++r) {
    if (gl[static_cast<std::size_t>(r)] == gu[static_cast<std::size_t>(r)]) row_c[static_cast<std::size_t>(r)] = k.m_c++;
    else row_d[static_cast<std::size_t>(r)] = k.m_d++, s.d_s.push_back(std::pow(10.0, e(*rng)));
  }
  const int nnz_j = p.numJacobianNonzeros(), nnz_h = p.numHessianNonzeros();
  std::vector<int> jr(static_cast<std::size_t>(nnz_j)), jcl(jr.size()), hr(static_cast<std::size_t>(nnz_h)), hc(hr.size());
  std::vector<double> jv(jr.size()), hv(hr.size());
  p.jacobianStructure(jr.data(), jcl.data());
  p.constraints(x.data(), nullptr, jv.data());
  p.hessianStructure(hr.data(), hc.data());
  p.hessianValues(x.data(), 1.0, lambda.data(), hv.data());
  for (int t = 0; t < nnz_j; ++t) {
    const int col = compressed[static_cast<std::size_t>(jcl[static_cast<std::size_t>(t)])];
    if (col < 0) continue;
    const int r = jr[static_cast<std::size_t>(t)];
    if (row_c[static_cast<std::size_t>(r)] >= 0) {
      k.jc_row.push_back(row_c[static_cast<std::size_t>(r)]), k.jc_col.push_back(col), s.jc.push_back(jv[static_cast<std::size_t>(t)]);
    } else {
      k.jd_row.push_back(row_d[static_cast<std::size_t>(r)]), k.jd_col.push_back(col), s.jd.push_back(jv[static_cast<std::size_t>(t)]);
    }
  }
  for (int t = 0; t < nnz_h; ++t) {
    const int a = compressed[static_cast<std::size_t>(hr[static_cast<std::size_t>(t)])];
    const int b = compressed[static_cast<std::size_t>(hc[static_cast<std::size_t>(t)])];
    if (a < 0 || b < 0) continue;
    k.w_row.push_back(a), k.w_col.push_back(b), s.w.push_back(hv[static_cast<std::size_t>(t)]);
  }
  return s;
}

/// The whole augmented matrix, dense.
Eigen::MatrixXd denseAugmented(const System& s, const KktValues& v) {
  const KktPattern& k = s.pattern;
  const int n = k.n, ns = k.m_d, mc = k.m_c, md = k.m_d, N = n + ns + mc + md;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
  if (v.w)
    for (std::size_t t = 0; t < k.w_row.size(); ++t) {
      const int a = k.w_row[t], b = k.w_col[t];
      A(a, b) += v.w_factor * v.w[t];
      if (a != b) A(b, a) += v.w_factor * v.w[t];
    }
  for (int i = 0; i < n; ++i) A(i, i) += (v.d_x ? v.d_x[i] : 0.0) + v.delta_x;
  for (int i = 0; i < ns; ++i) A(n + i, n + i) += (v.d_s ? v.d_s[i] : 0.0) + v.delta_s;
  for (std::size_t t = 0; t < k.jc_row.size(); ++t) {
    A(n + ns + k.jc_row[t], k.jc_col[t]) += v.jc[t];
    A(k.jc_col[t], n + ns + k.jc_row[t]) += v.jc[t];
  }
  for (int r = 0; r < mc; ++r) A(n + ns + r, n + ns + r) += (v.d_c ? v.d_c[r] : 0.0) - v.delta_c;
  for (std::size_t t = 0; t < k.jd_row.size(); ++t) {
    A(n + ns + mc + k.jd_row[t], k.jd_col[t]) += v.jd[t];
    A(k.jd_col[t], n + ns + mc + k.jd_row[t]) += v.jd[t];
  }
  for (int r = 0; r < md; ++r) {
    A(n + ns + mc + r, n + r) = A(n + r, n + ns + mc + r) = -1.0;
    A(n + ns + mc + r, n + ns + mc + r) += (v.d_d ? v.d_d[r] : 0.0) - v.delta_d;
  }
  return A;
}

int negativeEigenvalues(const Eigen::MatrixXd& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  const double tol = 1e-12 * eig.eigenvalues().cwiseAbs().maxCoeff();
  int neg = 0;
  for (int i = 0; i < A.rows(); ++i) {
    EXPECT_GT(std::abs(eig.eigenvalues()[i]), tol) << "the test matrix is singular";
    if (eig.eigenvalues()[i] < 0) ++neg;
  }
  return neg;
}

/// Solves with the condensed solver and compares with a dense solve; returns the relative error.
double solveError(CondensedKkt* kkt, const System& s, const KktValues& v, std::mt19937* rng) {
  const KktPattern& k = s.pattern;
  const Eigen::MatrixXd A = denseAugmented(s, v);
  std::normal_distribution<double> g;
  Eigen::VectorXd b(A.rows());
  for (int i = 0; i < b.size(); ++i) b[i] = g(*rng);
  const Eigen::VectorXd ref = A.fullPivLu().solve(b);
  Eigen::VectorXd sol(A.rows());
  const int n = k.n, ns = k.m_d, mc = k.m_c;
  EXPECT_TRUE(kkt->solve(b.data(), b.data() + n, b.data() + n + ns, b.data() + n + ns + mc, sol.data(), sol.data() + n,
                         sol.data() + n + ns, sol.data() + n + ns + mc));
  // Relative to the size of the solution; the barrier diagonals span 16 orders of magnitude,
  // so the residual is the fairer measure of the two as well.
  const double residual = (A * sol - b).norm() / (A.norm() * sol.norm() + b.norm());
  EXPECT_LT(residual, 1e-12);
  return (sol - ref).norm() / ref.norm();
}

TEST(CondensedKkt, InertiaAndSolutionMatchDenseOnRealStructure) {
  std::mt19937 rng(21);
  int checked = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const bool convex = trial % 3 != 2;  // a third with the plain (indefinite) Hessian
    System s = realSystem(&rng, convex);
    ASSERT_GT(s.pattern.m_c, 0);
    ASSERT_GT(s.pattern.m_d, 0);
    CondensedKkt kkt;
    kkt.analyse(s.pattern);
    EXPECT_EQ(kkt.rows(), s.pattern.n + s.pattern.m_c);
    KktValues v = s.values();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    v.delta_x = trial % 2 ? 0.0 : 1e-4 * u(rng);
    v.delta_c = trial % 4 == 1 ? 1e-8 : 0.0;
    v.delta_s = v.delta_x;
    const CondensedKkt::Factor f = kkt.factor(v);
    if (f != CondensedKkt::Factor::kOk) {
      ADD_FAILURE() << "trial " << trial << ": factorisation failed";
      continue;
    }
    const Eigen::MatrixXd A = denseAugmented(s, v);
    EXPECT_EQ(kkt.negativeEigenvalues(), negativeEigenvalues(A)) << "trial " << trial;
    EXPECT_LT(solveError(&kkt, s, v, &rng), 1e-6) << "trial " << trial;
    ++checked;
  }
  EXPECT_EQ(checked, 12);
}

// An interior-point iteration allocates nothing in the KKT solver: after analyse(), factorising
// new values and solving (with its residual check and refinement) use only what analyse() sized.
TEST(CondensedKkt, FactorAndSolveAllocateNothing) {
  std::mt19937 rng(31);
  System s = realSystem(&rng);
  CondensedKkt kkt;
  kkt.analyse(s.pattern);
  const KktPattern& k = s.pattern;
  std::vector<double> rx(static_cast<std::size_t>(k.n), 1.0), rs(static_cast<std::size_t>(k.m_d), 0.5),
      rc(static_cast<std::size_t>(k.m_c), -1.0), rd(static_cast<std::size_t>(k.m_d), 0.25);
  std::vector<double> x(rx.size()), sl(rs.size()), c(rc.size()), d(rd.size());
  std::uniform_real_distribution<double> e(-3.0, 3.0);
  const long before = planemap::testing::allocationCount();
  int factored = 0;
  for (int round = 0; round < 3; ++round) {
    for (double& v : s.d_x)
      if (v != 0.0) v = std::pow(10.0, e(rng));
    for (double& v : s.d_s) v = std::pow(10.0, e(rng));
    KktValues v = s.values();
    v.delta_x = 1e-6 * round;
    if (kkt.factor(v) != CondensedKkt::Factor::kOk) continue;
    ++factored;
    kkt.solve(rx.data(), rs.data(), rc.data(), rd.data(), x.data(), sl.data(), c.data(), d.data());
    kkt.solve(x.data(), sl.data(), c.data(), d.data(), rx.data(), rs.data(), rc.data(), rd.data());
  }
  EXPECT_EQ(planemap::testing::allocationCount(), before) << "factor() or solve() allocated";
  EXPECT_EQ(factored, 3);
  // The counter does count: one vector, at least one allocation.
  { std::vector<double> probe(16, 1.0); EXPECT_GT(planemap::testing::allocationCount(), before); }
}

// Near convergence the barrier diagonals span 16 orders of magnitude and the dense eigenvalues
// are no oracle any more; the solution's backward error (the residual of the whole augmented
// system) still is.
TEST(CondensedKkt, BarrierDiagonalsOverSixteenDecadesKeepTheResidualSmall) {
  std::mt19937 rng(34);
  for (int trial = 0; trial < 6; ++trial) {
    System s = realSystem(&rng, true, 8.0);
    CondensedKkt kkt;
    kkt.analyse(s.pattern);
    const KktValues v = s.values();
    ASSERT_EQ(kkt.factor(v), CondensedKkt::Factor::kOk) << "trial " << trial;
    const Eigen::MatrixXd A = denseAugmented(s, v);
    std::normal_distribution<double> g;
    Eigen::VectorXd b(A.rows()), sol(A.rows());
    for (int i = 0; i < b.size(); ++i) b[i] = g(rng);
    const int n = s.pattern.n, ns = s.pattern.m_d, mc = s.pattern.m_c;
    kkt.solve(b.data(), b.data() + n, b.data() + n + ns, b.data() + n + ns + mc, sol.data(), sol.data() + n,
              sol.data() + n + ns, sol.data() + n + ns + mc);
    EXPECT_LT((A * sol - b).norm() / (A.norm() * sol.norm() + b.norm()), 1e-12) << "trial " << trial;
  }
}

// The restoration phase hands the solver nonzero D_c and D_d (negative), and Ipopt's
// least-squares multiplier estimate hands it W = 0 with D_s = 0 (the slack rows then decouple):
// both against the dense solve.
TEST(CondensedKkt, RestorationAndMultiplierSystems) {
  std::mt19937 rng(5);
  System s = realSystem(&rng);
  std::uniform_real_distribution<double> u(0.1, 10.0);
  for (int r = 0; r < s.pattern.m_c; ++r) s.d_c.push_back(-u(rng));
  for (int r = 0; r < s.pattern.m_d; ++r) s.d_d.push_back(-u(rng));
  CondensedKkt kkt;
  kkt.analyse(s.pattern);
  KktValues v = s.values();
  ASSERT_EQ(kkt.factor(v), CondensedKkt::Factor::kOk);
  EXPECT_EQ(kkt.negativeEigenvalues(), negativeEigenvalues(denseAugmented(s, v)));
  EXPECT_LT(solveError(&kkt, s, v, &rng), 1e-6);

  KktValues lsq;  // Ipopt's least-squares multipliers: [I 0 J_cᵀ J_dᵀ; 0 0 0 −I; J_c ...; J_d −I ...]
  lsq.w = nullptr;
  lsq.w_factor = 0.0;
  lsq.delta_x = 1.0;
  lsq.jc = s.jc.data();
  lsq.jd = s.jd.data();
  ASSERT_EQ(kkt.factor(lsq), CondensedKkt::Factor::kOk);
  EXPECT_EQ(kkt.negativeEigenvalues(), s.pattern.m_c + s.pattern.m_d);
  EXPECT_LT(solveError(&kkt, s, lsq, &rng), 1e-8);
}

// The free knots' positions have no curvature of their own; where the ESDF is flat their rows
// of H are exactly zero. Without the congruence that is a zero pivot; with it the factorisation
// goes through and agrees with the dense solve.
TEST(CondensedKkt, ZeroHessianRowsOfFreePositionsNeedTheCongruence) {
  std::mt19937 rng(8);
  System s = realSystem(&rng);
  // Flat ESDF: the clearance rows no longer depend on the positions; no barrier term on them.
  planemap::testing::MsFixture f;
  const MsProblem p(f.map, f.spec, f.limits, f.config);
  std::vector<bool> is_position(static_cast<std::size_t>(s.pattern.n), false);
  {
    int c = 0;
    std::vector<double> xl(static_cast<std::size_t>(p.numVariables())), xu(xl.size()),
        gl(static_cast<std::size_t>(p.numConstraints())), gu(gl.size());
    p.bounds(xl.data(), xu.data(), gl.data(), gu.data());
    for (int i = 0; i < p.numVariables(); ++i) {
      if (xl[static_cast<std::size_t>(i)] == xu[static_cast<std::size_t>(i)]) continue;
      for (int k = 0; k < p.numKnots(); ++k)
        if (p.positionVar(k) == i || p.positionVar(k) + 1 == i) is_position[static_cast<std::size_t>(c)] = true;
      ++c;
    }
  }
  int zeroed = 0;
  for (std::size_t t = 0; t < s.jd.size(); ++t)
    if (is_position[static_cast<std::size_t>(s.pattern.jd_col[t])]) s.jd[t] = 0.0, ++zeroed;
  ASSERT_GT(zeroed, 0);
  CondensedKktConfig plain;
  plain.congruence_weight = 0.0;
  CondensedKkt without(plain);
  without.analyse(s.pattern);
  EXPECT_EQ(without.factor(s.values()), CondensedKkt::Factor::kZeroPivot);
  CondensedKkt with;
  with.analyse(s.pattern);
  ASSERT_EQ(with.factor(s.values()), CondensedKkt::Factor::kOk);
  EXPECT_GT(with.alpha(), 0.0);
  EXPECT_EQ(with.negativeEigenvalues(), negativeEigenvalues(denseAugmented(s, s.values())));
  EXPECT_LT(solveError(&with, s, s.values(), &rng), 1e-6);
}

// What a pivot-free order cannot do: a nonsingular matrix whose first pivot is zero (it needs a
// 2×2 pivot), and a singular one (two equal equality rows). Both are reported as zero pivots.
TEST(CondensedKkt, ZeroPivotsAreReported) {
  KktPattern k;
  k.n = 2;
  k.w_row = {1};
  k.w_col = {0};
  CondensedKkt kkt;
  kkt.analyse(k);
  const double w[] = {1.0};
  KktValues v;
  v.w = w;  // W = [0 1; 1 0]: eigenvalues ±1
  EXPECT_EQ(kkt.factor(v), CondensedKkt::Factor::kZeroPivot);

  KktPattern two;
  two.n = 2;
  two.m_c = 2;
  two.w_row = {0, 1};
  two.w_col = {0, 1};
  two.jc_row = {0, 0, 1, 1};
  two.jc_col = {0, 1, 0, 1};
  CondensedKkt singular;
  singular.analyse(two);
  const double w2[] = {1.0, 1.0}, jc[] = {1.0, 2.0, 1.0, 2.0};
  KktValues v2;
  v2.w = w2;
  v2.jc = jc;
  EXPECT_EQ(singular.factor(v2), CondensedKkt::Factor::kZeroPivot);
  // Independent rows: fine, and the inertia is the dense one (2 positive, 2 negative).
  const double jc_ok[] = {1.0, 2.0, -1.0, 0.5};
  v2.jc = jc_ok;
  ASSERT_EQ(singular.factor(v2), CondensedKkt::Factor::kOk);
  EXPECT_EQ(singular.negativeEigenvalues(), 2);
  // A negative slack diagonal is not a barrier term: refused.
  KktPattern ineq;
  ineq.n = 1;
  ineq.m_d = 1;
  ineq.jd_row = {0};
  ineq.jd_col = {0};
  CondensedKkt bad;
  bad.analyse(ineq);
  const double jd[] = {1.0}, ds[] = {-1.0};
  KktValues v3;
  v3.delta_x = 1.0;
  v3.jd = jd;
  v3.d_s = ds;
  EXPECT_EQ(bad.factor(v3), CondensedKkt::Factor::kBadValues);
}

// Ipopt's first systems have W = 0; the real W then comes with its own pattern, which setW
// maps into the envelope the Jacobian spans without a new analysis (the factor is the same as
// analysing with W from the start), and refuses when an entry lies outside it.
TEST(CondensedKkt, SetWMapsIntoTheEnvelopeOrRefuses) {
  std::mt19937 rng(17);
  System s = realSystem(&rng);
  KktPattern without_w = s.pattern;
  without_w.w_row.clear();
  without_w.w_col.clear();
  CondensedKkt late, early;
  late.analyse(without_w);
  early.analyse(s.pattern);
  ASSERT_TRUE(late.setW(s.pattern.w_row, s.pattern.w_col));
  EXPECT_EQ(late.envelopeSize(), early.envelopeSize());
  ASSERT_EQ(late.factor(s.values()), CondensedKkt::Factor::kOk);
  ASSERT_EQ(early.factor(s.values()), CondensedKkt::Factor::kOk);
  EXPECT_EQ(late.negativeEigenvalues(), early.negativeEigenvalues());
  EXPECT_LT(solveError(&late, s, s.values(), &rng), 1e-6);
  // An entry coupling the first and the last variable is far outside a banded envelope.
  std::vector<int> rows = s.pattern.w_row, cols = s.pattern.w_col;
  rows.push_back(s.pattern.n - 1);
  cols.push_back(0);
  EXPECT_FALSE(late.setW(rows, cols));
}

// Ordered in time, the envelope of a chain of segments grows linearly with the chain.
TEST(CondensedKkt, EnvelopeIsBandedInTime) {
  planemap::testing::MsFixture f;
  std::mt19937 rng(3);
  std::vector<double> per_row;
  for (int segments : {2, 8, 32}) {
    f.spec.segments_per_part = {segments, segments};
    const MsProblem p(f.map, f.spec, f.limits, f.config);
    KktPattern k;
    k.n = p.numVariables();
    std::vector<double> gl(static_cast<std::size_t>(p.numConstraints())), gu(gl.size()), xl(static_cast<std::size_t>(k.n)), xu(xl.size());
    p.bounds(xl.data(), xu.data(), gl.data(), gu.data());
    std::vector<int> jr(static_cast<std::size_t>(p.numJacobianNonzeros())), jc(jr.size());
    p.jacobianStructure(jr.data(), jc.data());
    std::vector<int> crow(gl.size(), -1), drow(gl.size(), -1);
    for (std::size_t r = 0; r < gl.size(); ++r) (gl[r] == gu[r] ? crow[r] = k.m_c++ : drow[r] = k.m_d++);
    for (std::size_t t = 0; t < jr.size(); ++t) {
      const std::size_t r = static_cast<std::size_t>(jr[t]);
      if (crow[r] >= 0) k.jc_row.push_back(crow[r]), k.jc_col.push_back(jc[t]);
      else k.jd_row.push_back(drow[r]), k.jd_col.push_back(jc[t]);
    }
    std::vector<int> hr(static_cast<std::size_t>(p.numHessianNonzeros())), hc(hr.size());
    p.hessianStructure(hr.data(), hc.data());
    k.w_row = hr;
    k.w_col = hc;
    for (int i = 0; i < k.n; ++i) k.order_key.push_back(p.orderKey(i));
    CondensedKkt kkt;
    kkt.analyse(k);
    per_row.push_back(static_cast<double>(kkt.envelopeSize()) / kkt.rows());
  }
  // Entries per row stay the same (the band), within a little for the ends.
  EXPECT_LT(per_row[2], 1.2 * per_row[1]);
  EXPECT_LT(per_row[2], 30.0);
}

}  // namespace
}  // namespace planemap::runtime
