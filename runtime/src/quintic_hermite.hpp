#pragma once
// Quintic Hermite segments: p(τ), τ ∈ [0, 1], from the value and first two derivatives at both
// ends. With real time t = τT, the data in seconds d = [p0, ṗ0, p̈0, p1, ṗ1, p̈1] give the
// τ-data S(T) d, S = diag(1, T, T², 1, T, T²), and the monomial coefficients a = H S(T) d.
#include <Eigen/Core>

namespace planemap::runtime {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

struct QuinticHermite {
  Mat6 H;        ///< τ-data -> monomial coefficients
  Mat6 jerk_Q;   ///< ∫_0^1 p'''(τ)² dτ = d̂ᵀ Q d̂ for τ-data d̂
  static const QuinticHermite& get();
  /// Row g with g·d̂ = d^m p/dτ^m at τ.
  static Vec6 derivativeRow(const Mat6& H, double tau, int m);
};

inline Vec6 scaleData(const Vec6& d, double T) {
  Vec6 s = d;
  s[1] *= T; s[2] *= T * T; s[4] *= T; s[5] *= T * T;
  return s;
}
/// dS(T)/dT · d
inline Vec6 scaleDataDT(const Vec6& d, double T) {
  Vec6 s;
  s << 0.0, d[1], 2.0 * T * d[2], 0.0, d[4], 2.0 * T * d[5];
  return s;
}
inline Vec6 scaleDiag(double T) {
  Vec6 s;
  s << 1.0, T, T * T, 1.0, T, T * T;
  return s;
}

}  // namespace planemap::runtime
