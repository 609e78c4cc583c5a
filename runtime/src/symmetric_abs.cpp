// The absolute value of a symmetric 13×13 matrix (symmetric_abs.hpp).
//
// Every Hessian block of the trajectory NLP has two to four negative eigenvalues (multilayer
// low_to_high: 512, 236 and 89 blocks of 837 with 2, 3 and 4), so rather than all 13
// eigenvectors (QR iterations with the vectors accumulated, the most of a full
// eigendecomposition's instructions) H is reduced to a tridiagonal T = Qᵀ H Q (Householder),
// T's eigenvalues are found alone, and each negative one's eigenvector of T by inverse
// iteration (σ just below λ, two O(13) solves, each orthogonalised against the vectors already
// found, so that a cluster of equal eigenvalues gives a basis of its space), then v = Q y and
// |H| = H − 2 Σ_{λ < 0} λ v vᵀ. A vector whose residual |Ty − λy| is not at rounding level, or
// more than six negative eigenvalues, sends the matrix to the full eigendecomposition.
#include "planemap/runtime/symmetric_abs.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace planemap::runtime {
namespace {

using Vec13 = Eigen::Matrix<double, 13, 1>;
using Mat13 = Eigen::Matrix<double, 13, 13>;

/// Solves (T − σI) y = b in place for the symmetric tridiagonal T (diagonal d, off-diagonal e)
/// by Gaussian elimination with partial pivoting (LAPACK's dgttrf and dgtts2); a zero pivot is
/// replaced by `tiny` (as inverse iteration does: the solution is then large along the
/// eigenvector, which is what is wanted).
struct ShiftedTridiagonalLu {
  double dd[13], dl[12], du[12], du2[11];
  bool swap[12];
  void factor(const Vec13& d, const Eigen::Matrix<double, 12, 1>& e, double sigma, double tiny) {
    for (int i = 0; i < 13; ++i) dd[i] = d[i] - sigma;
    for (int i = 0; i < 12; ++i) dl[i] = du[i] = e[i];
    for (int i = 0; i < 12; ++i) {
      if (i < 11) du2[i] = 0.0;
      if (std::abs(dd[i]) >= std::abs(dl[i])) {
        swap[i] = false;
        if (dd[i] == 0.0) dd[i] = tiny;
        const double f = dl[i] / dd[i];
        dl[i] = f;
        dd[i + 1] -= f * du[i];
      } else {
        swap[i] = true;
        const double f = dd[i] / dl[i];
        dd[i] = dl[i];
        dl[i] = f;
        const double t = du[i];
        du[i] = dd[i + 1];
        dd[i + 1] = t - f * dd[i + 1];
        if (i < 11) {
          du2[i] = du[i + 1];
          du[i + 1] = -f * du[i + 1];
        }
      }
    }
    if (dd[12] == 0.0) dd[12] = tiny;
  }
  void solve(Vec13* bp) const {
    Vec13& b = *bp;
    for (int i = 0; i < 12; ++i) {
      if (!swap[i]) {
        b[i + 1] -= dl[i] * b[i];
      } else {
        const double t = b[i];
        b[i] = b[i + 1];
        b[i + 1] = t - dl[i] * b[i];
      }
    }
    b[12] /= dd[12];
    b[11] = (b[11] - du[11] * b[12]) / dd[11];
    for (int i = 10; i >= 0; --i) b[i] = (b[i] - du[i] * b[i + 1] - du2[i] * b[i + 2]) / dd[i];
  }
};

}  // namespace

void flipNegativeEigenvalues(Mat13* Hp) {
  Mat13& H = *Hp;
  const Eigen::Tridiagonalization<Mat13> tri(H);  // fixed-size: no allocation
  const Vec13 d = tri.diagonal();
  const Eigen::Matrix<double, 12, 1> e = tri.subDiagonal();
  Eigen::SelfAdjointEigenSolver<Mat13> eig;
  eig.computeFromTridiagonal(d, e, Eigen::EigenvaluesOnly);
  const Vec13 lambda = eig.eigenvalues();  // ascending
  const double scale = lambda.cwiseAbs().maxCoeff();
  if (eig.info() != Eigen::Success || !(scale > 0.0) || !std::isfinite(scale)) return;
  const double tiny = 1e-14 * scale;  // below this a flip is lost in H's own rounding
  int neg = 0;
  while (neg < 13 && lambda[neg] < -tiny) ++neg;
  if (neg == 0) return;
  constexpr int kMostNegative = 6;
  Eigen::Matrix<double, 13, kMostNegative> Y;  // eigenvectors of T
  bool ok = neg <= kMostNegative;
  ShiftedTridiagonalLu lu;
  for (int i = 0; i < neg && ok; ++i) {
    lu.factor(d, e, lambda[i] - 1e-12 * scale, tiny);
    Vec13 y;
    for (int a = 0; a < 13; ++a) y[a] = 1.0 + 0.1 * a;  // any start with a part in every direction
    for (int step = 0; step < 2 && ok; ++step) {
      lu.solve(&y);
      for (int j = 0; j < i; ++j) y -= Y.col(j).dot(y) * Y.col(j);
      const double norm = y.norm();
      ok = norm > 0.0 && std::isfinite(norm);
      if (ok) y /= norm;
    }
    if (!ok) break;
    double r2 = 0.0;  // |T y − λ y|²
    for (int a = 0; a < 13; ++a) {
      double t = (d[a] - lambda[i]) * y[a];
      if (a > 0) t += e[a - 1] * y[a - 1];
      if (a < 12) t += e[a] * y[a + 1];
      r2 += t * t;
    }
    ok = r2 <= 1e-20 * scale * scale;
    Y.col(i) = y;
  }
  if (!ok) {
    eig.compute(H);
    const Mat13 VL = eig.eigenvectors() * eig.eigenvalues().cwiseAbs().asDiagonal();
    H = VL.lazyProduct(eig.eigenvectors().transpose());
    return;
  }
  // v = Q y for all of them at once (each Householder reflection applied to the block).
  const Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, kMostNegative> V = tri.matrixQ() * Y.leftCols(neg);
  const Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, kMostNegative> V2L =
      V * (2.0 * lambda.head(neg)).asDiagonal();
  H.noalias() -= V2L.lazyProduct(V.transpose());
}

}  // namespace planemap::runtime
