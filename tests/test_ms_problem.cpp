// The trajectory NLP: every analytic derivative against central finite differences, on a
// hand-made two-plane map; the quintic Hermite basis and the sampler against their definitions.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <cmath>
#include <new>
#include <random>

#include "allocation_counter.hpp"
#include "ms_fixture.hpp"
#include "planemap/common/geometry.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/speed_limit.hpp"
#include "planemap/runtime/symmetric_abs.hpp"


namespace planemap::runtime {
namespace {

using planemap::testing::linearGrid;
using planemap::testing::randomPoint;
using Fixture = planemap::testing::MsFixture;

TEST(MsProblem, ObjectiveGradientMatchesFiniteDifferences) {
  Fixture f;
  MsProblem p(f.map, f.spec, f.limits, f.config);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> x = randomPoint(p, &rng);
    std::vector<double> grad(x.size());
    p.objective(x.data(), grad.data());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
      std::vector<double> a = x, b = x;
      a[i] += h;
      b[i] -= h;
      const double fd = (p.objective(a.data(), nullptr) - p.objective(b.data(), nullptr)) / (2 * h);
      EXPECT_NEAR(grad[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "variable " << i;
    }
  }
}

TEST(MsProblem, JacobianMatchesFiniteDifferences) {
  Fixture f;
  MsProblem p(f.map, f.spec, f.limits, f.config);
  const int m = p.numConstraints(), nnz = p.numJacobianNonzeros();
  std::vector<int> rows(static_cast<std::size_t>(nnz)), cols(static_cast<std::size_t>(nnz));
  p.jacobianStructure(rows.data(), cols.data());
  std::mt19937 rng(7);
  int kinds_seen[6] = {0, 0, 0, 0, 0, 0};  // one per MsProblem::RowKind (six: kArcLength too)
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<double> x = randomPoint(p, &rng);
    std::vector<double> jac(static_cast<std::size_t>(nnz));
    p.constraints(x.data(), nullptr, jac.data());
    // Dense FD Jacobian; entries outside the structure must be zero.
    std::vector<std::vector<double>> dense(static_cast<std::size_t>(m), std::vector<double>(x.size(), 0.0));
    for (int e = 0; e < nnz; ++e) dense[static_cast<std::size_t>(rows[static_cast<std::size_t>(e)])][static_cast<std::size_t>(cols[static_cast<std::size_t>(e)])] += jac[static_cast<std::size_t>(e)];
    std::vector<double> ga(static_cast<std::size_t>(m)), gb(static_cast<std::size_t>(m));
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
      std::vector<double> a = x, b = x;
      a[i] += h;
      b[i] -= h;
      p.constraints(a.data(), ga.data(), nullptr);
      p.constraints(b.data(), gb.data(), nullptr);
      for (int r = 0; r < m; ++r) {
        const double fd = (ga[static_cast<std::size_t>(r)] - gb[static_cast<std::size_t>(r)]) / (2 * h);
        const double an = dense[static_cast<std::size_t>(r)][i];
        ASSERT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(fd)))
            << "row " << r << " (kind " << static_cast<int>(p.rowKind(r)) << ") variable " << i;
        if (std::abs(an) > 0) ++kinds_seen[static_cast<int>(p.rowKind(r))];
      }
    }
  }
  for (int k = 0; k < 5; ++k) EXPECT_GT(kinds_seen[k], 0) << "constraint kind " << k << " never exercised";
}

/// The Hessian of the Lagrangian σ f + λᵀ g as a dense symmetric matrix.
Eigen::MatrixXd denseHessian(const MsProblem& p, const std::vector<double>& x, double sigma, const std::vector<double>& lambda) {
  const int nnz = p.numHessianNonzeros();
  std::vector<int> rows(static_cast<std::size_t>(nnz)), cols(static_cast<std::size_t>(nnz));
  std::vector<double> values(static_cast<std::size_t>(nnz));
  p.hessianStructure(rows.data(), cols.data());
  p.hessianValues(x.data(), sigma, lambda.data(), values.data());
  const int n = p.numVariables();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int e = 0; e < nnz; ++e) {
    const int r = rows[static_cast<std::size_t>(e)], c = cols[static_cast<std::size_t>(e)];
    H(r, c) += values[static_cast<std::size_t>(e)];
    if (r != c) H(c, r) += values[static_cast<std::size_t>(e)];
  }
  return H;
}

/// σ ∇f + Jᵀ λ from the analytic gradient and Jacobian.
std::vector<double> lagrangianGradient(const MsProblem& p, const std::vector<double>& x, double sigma,
                                       const std::vector<double>& lambda) {
  const int nnz = p.numJacobianNonzeros();
  std::vector<int> rows(static_cast<std::size_t>(nnz)), cols(static_cast<std::size_t>(nnz));
  std::vector<double> jac(static_cast<std::size_t>(nnz)), grad(x.size());
  p.jacobianStructure(rows.data(), cols.data());
  p.objective(x.data(), grad.data());
  p.constraints(x.data(), nullptr, jac.data());
  for (double& g : grad) g *= sigma;
  for (int e = 0; e < nnz; ++e) {
    grad[static_cast<std::size_t>(cols[static_cast<std::size_t>(e)])] +=
        lambda[static_cast<std::size_t>(rows[static_cast<std::size_t>(e)])] * jac[static_cast<std::size_t>(e)];
  }
  return grad;
}

// The analytic Hessian (durations included) against central differences of the whole
// Lagrangian gradient (step 1e-5: at 1e-6 their rounding alone is 3e-6), to 2e-6 with the
// clearance rows' multipliers zero, and to 1e-4 with them: their curvature is the ESDF
// field's, which the Hessian leaves out (a bilinear field of float cells changes its gradient
// from cell to cell; here by 1e-5). The convexified one is positive semidefinite and equal to
// it where the exact one already is.
TEST(MsProblem, HessianMatchesFiniteDifferencesAndConvexifiedIsSemidefinite) {
  Fixture f;
  f.config.convex_hessian = false;
  const MsProblem exact(f.map, f.spec, f.limits, f.config);
  f.config.convex_hessian = true;
  const MsProblem convex(f.map, f.spec, f.limits, f.config);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const std::vector<double> x = randomPoint(exact, &rng);
    std::vector<double> lambda(static_cast<std::size_t>(exact.numConstraints()));
    for (double& l : lambda) l = u(rng);
    const bool with_clearance = trial % 2 == 1;
    if (!with_clearance)
      for (int r = 0; r < exact.numConstraints(); ++r)
        if (exact.rowKind(r) == MsProblem::RowKind::kEsdf) lambda[static_cast<std::size_t>(r)] = 0.0;
    const double tol = with_clearance ? 1e-4 : 2e-6;
    const double sigma = 0.7;
    const Eigen::MatrixXd H = denseHessian(exact, x, sigma, lambda);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double h = 1e-5 * std::max(1.0, std::abs(x[i]));
      std::vector<double> a = x, b = x;
      a[i] += h;
      b[i] -= h;
      const std::vector<double> ga = lagrangianGradient(exact, a, sigma, lambda), gb = lagrangianGradient(exact, b, sigma, lambda);
      for (std::size_t j = 0; j < x.size(); ++j) {
        const double fd = (ga[j] - gb[j]) / (2 * h);
        ASSERT_NEAR(H(static_cast<int>(j), static_cast<int>(i)), fd, tol * std::max(1.0, std::abs(fd)))
            << "entry " << j << ", " << i << (with_clearance ? " (clearance rows on)" : "");
      }
    }
    const Eigen::MatrixXd C = denseHessian(convex, x, sigma, lambda);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
    EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-8 * std::max(1.0, eig.eigenvalues().maxCoeff()));
    // With the constraints' curvature off (λ = 0) only the objective remains, whose blocks are
    // semidefinite where the durations are positive: both Hessians agree there.
    const std::vector<double> zero(lambda.size(), 0.0);
    const Eigen::MatrixXd E0 = denseHessian(exact, x, 1.0, zero), C0 = denseHessian(convex, x, 1.0, zero);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig0(E0);
    if (eig0.eigenvalues().minCoeff() >= 0.0) {
      EXPECT_LT((E0 - C0).norm(), 1e-6 * std::max(1.0, E0.norm()));
    }
  }
}

// The clearance rows' curvature term against its definition, (λ/d_s) ∇Iᵀ ∇²E ∇I at each row's
// node. On E = a + q |p|² the stencil's second derivative is exactly 2q I (the bilinear field's
// gradient at two points 2c cells apart differs by 2q times their distance), so the Hessian
// with the term minus the one without must be Σ (λ_r/d_s) 2q (∇xᵀ∇x + ∇yᵀ∇y) over the rows'
// dynamics variables; ∇x, ∇y (the node position's gradients) and the positions themselves come
// from the same rows on the linear fields E = x and E = y, which bilinear interpolation holds
// exactly.
TEST(MsProblem, ClearanceCurvatureIsTheFieldsSecondDerivative) {
  const double q = 0.08;
  auto withField = [](Fixture* f, double a, double bx, double by, double qq) {
    for (Plane& pl : f->map.planes) {
      PlaneGrid& g = pl.grid;
      g = linearGrid(a, bx, by);
      for (int r = 0; r < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c) g.esdf_m[g.index(r, c)] += static_cast<float>(qq * g.cellCenter(r, c).squaredNorm());
    }
  };
  Fixture fx, fy, fq0, fq2;
  withField(&fx, 0.0, 1.0, 0.0, 0.0);
  withField(&fy, 0.0, 0.0, 1.0, 0.0);
  withField(&fq0, 0.5, 0.0, 0.0, q);
  withField(&fq2, 0.5, 0.0, 0.0, q);
  for (Fixture* f : {&fx, &fy, &fq0, &fq2}) f->config.convex_hessian = false;
  fq0.config.esdf_curvature_stencil_cells = 0;
  fq2.config.esdf_curvature_stencil_cells = 2;
  const MsProblem px(fx.map, fx.spec, fx.limits, fx.config), py(fy.map, fy.spec, fy.limits, fy.config);
  const MsProblem p0(fq0.map, fq0.spec, fq0.limits, fq0.config), p2(fq2.map, fq2.spec, fq2.limits, fq2.config);
  const int m = px.numConstraints(), nnz = px.numJacobianNonzeros(), n = px.numVariables();
  const double ds = fx.limits.safety_distance_m, step = 2 * 0.1;
  std::vector<int> jr(static_cast<std::size_t>(nnz)), jc(jr.size());
  px.jacobianStructure(jr.data(), jc.data());
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> u(0.2, 2.0);
  int rows_used = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const std::vector<double> x = randomPoint(px, &rng);
    std::vector<double> gx(static_cast<std::size_t>(m)), gy(gx.size()), jx(static_cast<std::size_t>(nnz)), jy(jx.size());
    px.constraints(x.data(), gx.data(), jx.data());
    py.constraints(x.data(), gy.data(), jy.data());
    std::vector<double> lambda(static_cast<std::size_t>(m), 0.0);
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(n, n);
    for (int r = 0; r < m; ++r) {
      if (px.rowKind(r) != MsProblem::RowKind::kEsdf) continue;
      const MsProblem::RowId id = px.rowId(r);
      const Vec2 pos(gx[static_cast<std::size_t>(r)] * ds, gy[static_cast<std::size_t>(r)] * ds);
      // Rows at node 0 (no integral) and rows whose stencil leaves the grid keep λ = 0.
      if (id.node == 0 || pos.cwiseAbs().maxCoeff() > 5.0 - step - 0.1) continue;
      const double l = u(rng);
      lambda[static_cast<std::size_t>(r)] = l;
      ++rows_used;
      // The node position's gradient over the segment's dynamics variables (and nothing else).
      const int k = id.segment;
      auto dynamic = [&](int col) {
        return (col >= px.knotVar(k, 0) && col <= px.knotVar(k + 1, 5)) || col == px.durationVar(k);
      };
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(n), dy = Eigen::VectorXd::Zero(n);
      for (int e = 0; e < nnz; ++e) {
        if (jr[static_cast<std::size_t>(e)] != r || !dynamic(jc[static_cast<std::size_t>(e)])) continue;
        dx[jc[static_cast<std::size_t>(e)]] += jx[static_cast<std::size_t>(e)] * ds;
        dy[jc[static_cast<std::size_t>(e)]] += jy[static_cast<std::size_t>(e)] * ds;
      }
      expected += (l / ds) * 2.0 * q * (dx * dx.transpose() + dy * dy.transpose());
    }
    const Eigen::MatrixXd got = denseHessian(p2, x, 0.7, lambda) - denseHessian(p0, x, 0.7, lambda);
    const double scale = std::max(1e-12, expected.cwiseAbs().maxCoeff());
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-3 * scale) << "trial " << trial;
  }
  EXPECT_GT(rows_used, 10);
}

/// |H| by a full eigendecomposition, the reference for flipNegativeEigenvalues.
Eigen::MatrixXd absByEigendecomposition(const Eigen::MatrixXd& H) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  return eig.eigenvectors() * eig.eigenvalues().cwiseAbs().asDiagonal() * eig.eigenvectors().transpose();
}

// The flip (eigenvalues alone, inverse iteration for the negative ones) equals a full
// eigendecomposition's V |Λ| Vᵀ on matrices built to be hard for it: one to thirteen negative
// eigenvalues (past six it takes the full decomposition), clusters of equal ones, negative ones
// next to positive ones of the same size, tiny ones, zero and a semidefinite matrix unchanged.
TEST(SymmetricAbs, FlipEqualsAFullEigendecomposition) {
  using Mat13 = Eigen::Matrix<double, 13, 13>;
  std::mt19937 rng(17);
  std::normal_distribution<double> n01;
  auto randomOrthogonal = [&]() {
    Mat13 A;
    for (int i = 0; i < 169; ++i) A(i) = n01(rng);
    return Mat13(Eigen::HouseholderQR<Mat13>(A).householderQ());
  };
  std::vector<Eigen::Matrix<double, 13, 1>> spectra;
  for (int neg = 0; neg <= 13; ++neg) {
    Eigen::Matrix<double, 13, 1> l;
    for (int i = 0; i < 13; ++i) l[i] = i < neg ? -std::exp(3.0 * n01(rng)) : std::exp(3.0 * n01(rng));
    spectra.push_back(l);
  }
  Eigen::Matrix<double, 13, 1> cluster = Eigen::Matrix<double, 13, 1>::Constant(5.0);
  cluster.head<4>().setConstant(-2.0);  // four equal negative eigenvalues
  spectra.push_back(cluster);
  Eigen::Matrix<double, 13, 1> mirrored = Eigen::Matrix<double, 13, 1>::LinSpaced(13, 1.0, 13.0);
  mirrored.head<3>() << -3.0, -2.0, -1.0;  // −3 and 3, −2 and 2, −1 and 1
  spectra.push_back(mirrored);
  Eigen::Matrix<double, 13, 1> tiny = Eigen::Matrix<double, 13, 1>::Constant(1e3);
  tiny.head<3>() << -1e-9, -1e-13, 0.0;  // tiny and zero eigenvalues
  spectra.push_back(tiny);
  Eigen::Matrix<double, 13, 1> semidefinite = Eigen::Matrix<double, 13, 1>::LinSpaced(13, 0.0, 12.0);
  spectra.push_back(semidefinite);
  int negative_seen = 0;
  for (std::size_t t = 0; t < spectra.size(); ++t)
    for (int rep = 0; rep < 4; ++rep) {
      const Mat13 Q = randomOrthogonal();
      Mat13 H = Q * spectra[t].asDiagonal() * Q.transpose();
      H = 0.5 * (H + H.transpose()).eval();
      const Eigen::MatrixXd want = absByEigendecomposition(H);
      Mat13 got = H;
      flipNegativeEigenvalues(&got);
      const double scale = spectra[t].cwiseAbs().maxCoeff();
      EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-10 * scale) << "spectrum " << t << " repetition " << rep;
      negative_seen += (spectra[t].array() < 0.0).count() > 0;
    }
  EXPECT_GT(negative_seen, 40);
  Mat13 zero = Mat13::Zero();
  flipNegativeEigenvalues(&zero);
  EXPECT_EQ(zero.cwiseAbs().maxCoeff(), 0.0);
}

// The convexified Hessian's blocks are exactly the plain blocks' |H| (a full eigendecomposition of
// each block as the reference), at random points with large multipliers (many negative
// eigenvalues per block).
TEST(MsProblem, ConvexHessianBlocksAreTheAbsoluteValuesOfThePlainOnes) {
  Fixture f;
  f.config.convex_hessian = false;
  const MsProblem exact(f.map, f.spec, f.limits, f.config);
  f.config.convex_hessian = true;
  const MsProblem convex(f.map, f.spec, f.limits, f.config);
  ASSERT_EQ(exact.numHessianNonzeros(), 91 * exact.numSegments());  // one 13×13 lower triangle each, in order
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  int flipped = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const std::vector<double> x = randomPoint(exact, &rng);
    std::vector<double> lambda(static_cast<std::size_t>(exact.numConstraints()));
    for (double& l : lambda) l = u(rng);
    std::vector<double> ve(static_cast<std::size_t>(exact.numHessianNonzeros())), vc(ve.size());
    exact.hessianValues(x.data(), 0.7, lambda.data(), ve.data());
    convex.hessianValues(x.data(), 0.7, lambda.data(), vc.data());
    for (int k = 0; k < exact.numSegments(); ++k) {
      Eigen::MatrixXd E(13, 13), C(13, 13);
      const double* pe = ve.data() + 91 * k;
      const double* pc = vc.data() + 91 * k;
      for (int a = 0; a < 13; ++a)
        for (int b = 0; b <= a; ++b, ++pe, ++pc) E(a, b) = E(b, a) = *pe, C(a, b) = C(b, a) = *pc;
      const Eigen::MatrixXd want = absByEigendecomposition(E);
      EXPECT_LT((C - want).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, want.cwiseAbs().maxCoeff())) << "segment " << k;
      flipped += (C - E).norm() > 1e-8 * E.norm();
    }
  }
  EXPECT_GT(flipped, 0) << "no block had a negative eigenvalue";
}

// An Ipopt iteration allocates nothing in the NLP: after the first call, the objective, the
// constraints with their Jacobian and the Hessian (both kinds) at new points use only the
// problem's own scratch space.
TEST(MsProblem, EvaluationsAllocateNothing) {
  Fixture f;
  for (bool convex : {false, true}) {
    f.config.convex_hessian = convex;
    const MsProblem p(f.map, f.spec, f.limits, f.config);
    std::mt19937 rng(29);
    std::vector<std::vector<double>> points;
    for (int i = 0; i < 4; ++i) points.push_back(randomPoint(p, &rng));
    std::vector<double> grad(static_cast<std::size_t>(p.numVariables())), g(static_cast<std::size_t>(p.numConstraints()));
    std::vector<double> jac(static_cast<std::size_t>(p.numJacobianNonzeros())), h(static_cast<std::size_t>(p.numHessianNonzeros()));
    std::vector<double> lambda(g.size(), 0.5);
    double sink = p.objective(points[0].data(), grad.data());
    p.constraints(points[0].data(), g.data(), jac.data());
    p.hessianValues(points[0].data(), 1.0, lambda.data(), h.data());
    const long before = planemap::testing::allocationCount();
    for (const std::vector<double>& x : points) {
      sink += p.objective(x.data(), nullptr) + p.objective(x.data(), grad.data());
      p.constraints(x.data(), g.data(), jac.data());
      p.constraints(x.data(), g.data(), nullptr);
      p.hessianValues(x.data(), 0.7, lambda.data(), h.data());
      sink += g[0] + jac[0] + h[0];
    }
    EXPECT_EQ(planemap::testing::allocationCount(), before) << "an evaluation allocated (convex_hessian " << convex << ")";
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST(MsProblem, TrajectoryReproducesKnotDataAndShootingIntegral) {
  Fixture f;
  MsProblem p(f.map, f.spec, f.limits, f.config);
  std::mt19937 rng(11);
  const std::vector<double> x = randomPoint(p, &rng);
  const Trajectory t = p.trajectory(x.data());
  ASSERT_EQ(static_cast<int>(t.segments().size()), p.numSegments());
  std::vector<double> g(static_cast<std::size_t>(p.numConstraints()));
  p.constraints(x.data(), g.data(), nullptr);
  int shoot = 0;
  for (int k = 0; k < p.numSegments(); ++k) {
    const TrajectorySegment& s = t.segments()[static_cast<std::size_t>(k)];
    // At both ends the sampled state equals the knot data.
    const State a = t.sample(s.t0 + 1e-12), b = t.sample(s.t0 + s.duration - 1e-12);
    EXPECT_NEAR(a.omega, x[static_cast<std::size_t>(p.knotVar(k, 1))], 1e-6);
    EXPECT_NEAR(a.v, x[static_cast<std::size_t>(p.knotVar(k, 4))], 1e-6);
    EXPECT_NEAR(a.accel, x[static_cast<std::size_t>(p.knotVar(k, 5))], 1e-5);
    EXPECT_NEAR(b.v, x[static_cast<std::size_t>(p.knotVar(k + 1, 4))], 1e-6);
    EXPECT_NEAR(b.accel, x[static_cast<std::size_t>(p.knotVar(k + 1, 5))], 1e-5);
    // The end position the sampler integrates = start + (end - start - shooting residual).
    while (p.rowKind(shoot) != MsProblem::RowKind::kShooting) ++shoot;
    const Vec2 residual(g[static_cast<std::size_t>(shoot)], g[static_cast<std::size_t>(shoot + 1)]);
    shoot += 2;
    const Vec2 integrated = p.segmentEnd(x.data(), k) - residual;
    const Vec3 world = s.world_from_plane * Vec3(integrated.x(), integrated.y(), 0.0);
    EXPECT_LT((world - b.position).norm(), 1e-6) << "segment " << k;
  }
}

TEST(Trajectory, SampleFindsTheRightSegmentAndAllocatesNothing) {
  Fixture f;
  MsProblem p(f.map, f.spec, f.limits, f.config);
  std::mt19937 rng(13);
  const std::vector<double> x = randomPoint(p, &rng);
  const Trajectory t = p.trajectory(x.data());
  const auto& segs = t.segments();
  // The segment found by binary search is the one a linear scan finds.
  for (int i = 0; i <= 1000; ++i) {
    const double time = t.duration() * i / 1000.0;
    std::size_t k = 0;
    while (k + 1 < segs.size() && segs[k + 1].t0 <= time) ++k;
    EXPECT_EQ(t.sample(time).plane, segs[k].plane) << time;
  }
  // Outside [0, duration] the state is clamped to the ends.
  EXPECT_EQ(t.sample(-5.0).position, t.sample(0.0).position);
  EXPECT_EQ(t.sample(t.duration() + 5.0).position, t.sample(t.duration()).position);
  const long before = planemap::testing::allocationCount();
  double sink = 0.0;
  for (int i = 0; i < 10000; ++i) sink += t.sample(t.duration() * (i % 997) / 997.0).v;
  EXPECT_EQ(planemap::testing::allocationCount(), before) << "sample() allocated";
  EXPECT_TRUE(std::isfinite(sink));
  // The counter does count: one vector, at least one allocation.
  { std::vector<double> probe(16, sink); EXPECT_GT(planemap::testing::allocationCount(), before); }
}

TEST(MsProblem, EsdfBilinearGradientAndExactness) {
  PlaneGrid g = linearGrid(0.0, 0.0, 0.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4.5, 4.5), e(-1.0, 2.0);
  for (float& v : g.esdf_m) v = static_cast<float>(e(rng));
  for (int i = 0; i < 200; ++i) {
    const Vec2 p(u(rng), u(rng));
    Vec2 grad;
    esdfBilinear(g, p, &grad);
    for (int d = 0; d < 2; ++d) {
      Vec2 a = p, b = p;
      a[d] += 1e-7;
      b[d] -= 1e-7;
      EXPECT_NEAR(grad[d], (esdfBilinear(g, a) - esdfBilinear(g, b)) / 2e-7, 1e-4);
    }
  }
  // At a cell centre the value is the cell's.
  EXPECT_NEAR(esdfBilinear(g, g.cellCenter(40, 61)), g.esdf_m[g.index(40, 61)], 1e-9);
  // Outside the grid it keeps falling.
  EXPECT_LT(esdfBilinear(g, Vec2(-7, 0)), esdfBilinear(g, Vec2(-6, 0)));
}

TEST(SpeedLimit, HalfEllipsesAndDerivative) {
  RobotLimits l;
  const double a30 = M_PI / 6;
  EXPECT_NEAR(speedLimit(l, a30, 0.0), l.v_max_mps * l.rising_speed_ratio_at_30deg, 1e-12);
  EXPECT_NEAR(speedLimit(l, a30, M_PI), l.v_max_mps * l.declining_speed_ratio_at_30deg, 1e-12);
  EXPECT_NEAR(speedLimit(l, a30, M_PI / 2), l.v_max_mps, 1e-12);
  EXPECT_NEAR(speedLimit(l, 0.0, 1.0), l.v_max_mps, 1e-12);
  for (double h = -3.1; h < 3.1; h += 0.1) {
    double d;
    speedLimit(l, 0.4, h, &d);
    EXPECT_NEAR(d, (speedLimit(l, 0.4, h + 1e-7) - speedLimit(l, 0.4, h - 1e-7)) / 2e-7, 1e-5) << h;
  }
  // The second derivative against differences of the first, away from cos = 0 where r jumps.
  for (double h = -3.05; h < 3.1; h += 0.1) {
    if (std::abs(std::cos(h)) < 1e-3) continue;
    double d2, dp, dm;
    speedLimit(l, 0.4, h, nullptr, &d2);
    speedLimit(l, 0.4, h + 1e-6, &dp);
    speedLimit(l, 0.4, h - 1e-6, &dm);
    EXPECT_NEAR(d2, (dp - dm) / 2e-6, 1e-5) << h;
  }
}

}  // namespace
}  // namespace planemap::runtime
