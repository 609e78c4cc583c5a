#include "quintic_hermite.hpp"

#include <Eigen/LU>

namespace planemap::runtime {
namespace {

double falling(int j, int m) {  // j (j-1) ... (j-m+1)
  double f = 1.0;
  for (int i = 0; i < m; ++i) f *= (j - i);
  return f;
}

/// Row r with r·a = d^m/dτ^m Σ a_j τ^j at τ.
Vec6 monomialRow(double tau, int m) {
  Vec6 r = Vec6::Zero();
  for (int j = m; j < 6; ++j) r[j] = falling(j, m) * std::pow(tau, j - m);
  return r;
}

QuinticHermite build() {
  Mat6 M;
  for (int m = 0; m < 3; ++m) {
    M.row(m) = monomialRow(0.0, m).transpose();
    M.row(3 + m) = monomialRow(1.0, m).transpose();
  }
  QuinticHermite q;
  q.H = M.inverse();
  // Gram matrix of the third derivatives of the monomials on [0, 1].
  Mat6 G = Mat6::Zero();
  for (int i = 3; i < 6; ++i)
    for (int j = 3; j < 6; ++j) G(i, j) = falling(i, 3) * falling(j, 3) / (i + j - 5);
  q.jerk_Q = q.H.transpose() * G * q.H;
  return q;
}

}  // namespace

const QuinticHermite& QuinticHermite::get() {
  static const QuinticHermite q = build();
  return q;
}

Vec6 QuinticHermite::derivativeRow(const Mat6& H, double tau, int m) {
  return H.transpose() * monomialRow(tau, m);
}

}  // namespace planemap::runtime
