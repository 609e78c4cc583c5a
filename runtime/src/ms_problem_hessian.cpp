// The Hessian of MsProblem's Lagrangian, analytic, a 13×13 block per segment.
//
// Every node quantity q (θ, ω = θ̇, v = ṡ, a = s̈ at a Simpson node) is linear in the segment's
// Hermite data d with coefficients that are powers of the duration T: q = Σ_j g_j T^(p_j − m) d_j
// (p_j the power of T in the time scaling of datum j, m the derivative order). So
//   ∂²q/∂d² = 0,  ∂²q/∂T∂d_j = (p_j − m) g_j T^(p_j − m − 1),  ∂²q/∂T² = Σ_j (p_j − m)(p_j − m − 1) g_j T^(p_j − m − 2) d_j,
// and the Lagrangian L = σ f + Σ λ_r g_r(θ, ω, v, a, ∫) of the segment has
//   ∇²L = Σ_nodes Jᵀ C J + Σ_nodes Σ_q (∂L/∂q) ∇²q + (the integral's h' terms) + σ ∇²f,
// with J the gradients of (θ, v) at the node (over the data and T) and C the 2×2 curvature of L in
// them. The integral to node i is h Σ_{j ≤ i} w_ij Q_j with h = T/(3N), Simpson's weights w and
// the integrand Q = v (cos, sin)(θ − Δθ); the shooting rows are linear in it and the clearance
// rows are taken linear in it too (the ESDF's own gradient held at x: the bilinear field's
// curvature jumps between cells; the field's smoothed curvature is added apart, below). Writing K_j = Σ_i w_ij ∂L/∂I_i, that part of L is
// h Σ_j K_j·Q_j: it gives C its integrand curvature, ∂L/∂θ and ∂L/∂v their first-order terms,
// and (h' = 1/(3N)) the T row and column Σ_j K_j·∇Q_j. The start and end positions enter every
// row linearly with a constant gradient, so their rows and columns are zero and the block is the
// dynamics variables'. The objective's jerk term w T⁻⁵ (S d)ᵀ Q (S d) = w Σ Q_ab d_a d_b T^(p_a+p_b−5)
// is differentiated the same way.
#include <algorithm>
#include <cmath>

#include "ms_nodes.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/speed_limit.hpp"
#include "planemap/runtime/symmetric_abs.hpp"
#include "quintic_hermite.hpp"

namespace planemap::runtime {
namespace {

using Mat13 = Eigen::Matrix<double, 13, 13>;

/// T^e for the small integers e the block needs (−7 .. 2), computed once per block.
class PowersOfT {
 public:
  explicit PowersOfT(double T) {
    p_[kZero] = 1.0;
    for (int e = 1; e <= 2; ++e) p_[kZero + e] = p_[kZero + e - 1] * T;
    const double inv = 1.0 / T;
    for (int e = 1; e <= kZero; ++e) p_[kZero - e] = p_[kZero - e + 1] * inv;
  }
  double operator()(int e) const { return p_[kZero + e]; }

 private:
  static constexpr int kZero = 7;
  double p_[kZero + 3];
};

}  // namespace

void MsProblem::segmentHessian(const double* x, int k, double sigma, const double* lambda, const NodeEval* nodes,
                               double* block) const {
  const Segment& s = segments_[static_cast<std::size_t>(k)];
  const int N = config_.simpson_intervals;
  const double T = x[durationVar(k)], h = T / (3.0 * N);
  const PowersOfT powT(T);
  const Vec2* frozen = scratch_->frozen.data();
  // Per node: the curvature C in (θ, v), the first derivatives of L in θ, ω, v, a, and K.
  constexpr int kNodes = kMaxSimpsonIntervals + 1;
  Eigen::Matrix2d C[kNodes];
  double g_theta[kNodes], g_omega[kNodes], g_v[kNodes], g_a[kNodes];
  Vec2 lam_int[kNodes], K[kNodes];  // ∂L/∂I_i at the even nodes; K_j
  for (int j = 0; j <= N; ++j) {
    C[j].setZero();
    g_theta[j] = g_omega[j] = g_v[j] = g_a[j] = 0.0;
    lam_int[j].setZero();
  }
  const double sin_s = std::sin(limits_.stair_heading_max_rad), sin_s2 = sin_s * sin_s;
  for (int r = s.row_begin; r < s.row_end; ++r) {
    const Row& row = rows_[static_cast<std::size_t>(r)];
    const double lam = lambda[r];
    const int i = row.node;
    const NodeEval& n = nodes[i];
    const double phi = n.theta - s.yaw_offset;
    switch (row.kind) {
      case RowKind::kShooting: lam_int[i][row.variant] -= lam; break;
      case RowKind::kEsdf:  // the integral to node 0 is empty
        if (i > 0) lam_int[i] += (lam / limits_.safety_distance_m) * frozen[r];
        break;
      case RowKind::kCoupling: {
        // ±ω/ω_M ± v/V(ψ), ψ = φ forward and φ + π backward.
        const bool forward = row.variant < 2;
        const double sw = row.variant % 2 == 0 ? 1.0 : -1.0, sv = forward ? lam : -lam;
        double dV = 0.0, d2V = 0.0;
        const double V = speedLimit(limits_, s.inclination, forward ? phi : phi + M_PI, &dV, &d2V);
        const double inv1 = -dV / (V * V), inv2 = -d2V / (V * V) + 2.0 * dV * dV / (V * V * V);
        g_omega[i] += lam * sw / limits_.omega_max_radps;
        g_v[i] += sv / V;
        g_theta[i] += sv * n.v * inv1;
        C[i](0, 0) += sv * n.v * inv2;
        C[i](0, 1) += sv * inv1;
        C[i](1, 0) += sv * inv1;
        break;
      }
      case RowKind::kAccel: g_a[i] += lam / limits_.accel_max_mps2; break;
      case RowKind::kStair:
        g_theta[i] += lam * std::sin(2.0 * phi) / sin_s2;
        C[i](0, 0) += lam * 2.0 * std::cos(2.0 * phi) / sin_s2;
        break;
      case RowKind::kArcLength: break;  // linear in the data
    }
  }
  // K_j = Σ_{even i ≥ j} w_ij ∂L/∂I_i, by a backward sweep: node j weighs 4 inside every later
  // integral when odd, 2 when even (and 1 in its own), 1 when it is node 0.
  Vec2 later = Vec2::Zero();  // Σ_{even i > j} ∂L/∂I_i
  for (int j = N; j >= 0; --j) {
    if (j % 2) {
      K[j] = 4.0 * later;
    } else if (j == 0) {
      K[j] = later;
    } else {
      K[j] = lam_int[j] + 2.0 * later;
      later += lam_int[j];
    }
  }
  Vec13 u = Vec13::Zero();  // the h' term: (1/(3N)) Σ_j ∇Q_jᵀ K_j
  for (int j = 0; j <= N; ++j) {
    const NodeEval& n = nodes[j];
    const double phi = n.theta - s.yaw_offset, c = std::cos(phi), sn = std::sin(phi);
    const double kq_theta = n.v * (-K[j].x() * sn + K[j].y() * c);  // K·∂Q/∂θ
    const double kq_v = K[j].x() * c + K[j].y() * sn;                 // K·∂Q/∂v
    C[j](0, 0) += -h * n.v * (K[j].x() * c + K[j].y() * sn);
    C[j](0, 1) += h * (-K[j].x() * sn + K[j].y() * c);
    C[j](1, 0) += h * (-K[j].x() * sn + K[j].y() * c);
    g_theta[j] += h * kq_theta;
    g_v[j] += h * kq_v;
    u.noalias() += n.d_q.transpose() * K[j];
  }
  u /= 3.0 * N;

  Mat13 H = Mat13::Zero();
  // Σ Jᵀ C J over the nodes, J = [∇θ; ∇v] (2×13). ∇θ is zero outside θ's data and T, ∇v outside
  // s's data and T, and no row is curved in v alone (C₁₁ = 0: v enters the coupling rows
  // linearly, the integrand as v times a function of θ), so per node the sum is
  // C₀₀ aθ aθᵀ + C₀₁ (aθ avᵀ + av aθᵀ) over the 7 entries aθ, av of the two gradients.
  constexpr int kThetaT[7] = {0, 1, 2, 6, 7, 8, kT}, kArcT[7] = {3, 4, 5, 9, 10, 11, kT};
  Eigen::Matrix<double, 7, 7> Htt = Eigen::Matrix<double, 7, 7>::Zero(), Htv = Eigen::Matrix<double, 7, 7>::Zero();
  for (int j = 0; j <= N; ++j) {
    Eigen::Matrix<double, 7, 1> at, av;
    for (int a = 0; a < 7; ++a) at[a] = nodes[j].d_theta[kThetaT[a]], av[a] = nodes[j].d_v[kArcT[a]];
    Htt.noalias() += (C[j](0, 0) * at).lazyProduct(at.transpose());  // coefficient-wise: GEMM is slower at this size
    Htv.noalias() += (C[j](0, 1) * at).lazyProduct(av.transpose());
  }
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b) {
      H(kThetaT[a], kThetaT[b]) += Htt(a, b);
      H(kThetaT[a], kArcT[b]) += Htv(a, b);
      H(kArcT[b], kThetaT[a]) += Htv(a, b);
    }
  H.row(kT) += u.transpose();
  H.col(kT) += u;
  // The clearance rows' own curvature: (λ/d_s) ∇Iᵀ ∇²E ∇I at each of their nodes, with ∇²E the
  // field's second derivative by central differences of its gradient over ±c cells (c =
  // esdf_curvature_stencil_cells). The bilinear field itself is flat within a cell and kinks at
  // its edges, so a stencil of one cell sees the kinks and not the field's shape; without the
  // term at all, the quadratic model of a row next to a wall's corner or a flight's end is a
  // plane, and Ipopt took full steps 0.2 m into a wall (random building 8, s3_to_s5: 500
  // iterations; 34 with it; off by default, as it costs iterations on other routes: docs/runtime.md).
  // Only the dynamics variables' part: the free start position's rows
  // and columns stay out of the structure (their curvature would be the same ∇²E).
  if (config_.esdf_curvature_stencil_cells > 0) {
    const PlaneGrid& grid = map_.planes[static_cast<std::size_t>(s.plane)].grid;
    const Vec2 start = evalPos(s.start, x);
    const double step = config_.esdf_curvature_stencil_cells * grid.resolution_m;
    for (int r = s.row_begin; r < s.row_end; ++r) {
      const Row& row = rows_[static_cast<std::size_t>(r)];
      if (row.kind != RowKind::kEsdf || row.node == 0 || lambda[r] == 0.0) continue;
      const Vec2 p = start + nodes[row.node].integral;
      Vec2 gxp, gxm, gyp, gym;
      esdfBilinear(grid, p + Vec2(step, 0.0), &gxp);
      esdfBilinear(grid, p - Vec2(step, 0.0), &gxm);
      esdfBilinear(grid, p + Vec2(0.0, step), &gyp);
      esdfBilinear(grid, p - Vec2(0.0, step), &gym);
      Eigen::Matrix2d E2;
      E2.col(0) = (gxp - gxm) / (2.0 * step);
      E2.col(1) = (gyp - gym) / (2.0 * step);
      E2 = (0.5 * (lambda[r] / limits_.safety_distance_m)) * (E2 + E2.transpose()).eval();
      const Eigen::Matrix<double, 2, 13>& D = nodes[row.node].d_integral;
      const Eigen::Matrix<double, 2, 13> E2D = E2 * D;
      H.noalias() += D.transpose().lazyProduct(E2D);
    }
  }
  // The node quantities' own curvature in T: per channel and derivative order, the node rows
  // weighted by ∂L/∂q summed over the nodes.
  Vec6 dth, ds;
  for (int j = 0; j < 3; ++j) {
    dth[j] = x[6 * k + j], dth[3 + j] = x[6 * k + 6 + j];
    ds[j] = x[6 * k + 3 + j], ds[3 + j] = x[6 * k + 9 + j];
  }
  auto curvatureInT = [&](const double* weight, int m, const int* idx, const Vec6& d) {
    Vec6 r = Vec6::Zero();
    for (int j = 0; j <= N; ++j) r += weight[j] * node_rows_[static_cast<std::size_t>(3 * j + m)];
    for (int a = 0; a < 6; ++a) {
      const int e = kPowerOfT[a] - m;
      const double cross = e * powT(e - 1) * r[a];
      H(kT, idx[a]) += cross;
      H(idx[a], kT) += cross;
      H(kT, kT) += e * (e - 1) * powT(e - 2) * r[a] * d[a];
    }
  };
  curvatureInT(g_theta, 0, kTheta, dth);
  curvatureInT(g_omega, 1, kTheta, dth);
  curvatureInT(g_v, 1, kArc, ds);
  curvatureInT(g_a, 2, kArc, ds);
  // σ ∇² of the jerk objective.
  const QuinticHermite& qh = QuinticHermite::get();
  for (int ch = 0; ch < 2; ++ch) {
    const int* idx = ch == 0 ? kTheta : kArc;
    const Vec6& d = ch == 0 ? dth : ds;
    const double w = sigma * (ch == 0 ? config_.jerk_weight_yaw : config_.jerk_weight_arc);
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) {
        const int e = kPowerOfT[a] + kPowerOfT[b] - 5;
        const double q = w * qh.jerk_Q(a, b);
        H(idx[a], idx[b]) += 2.0 * q * powT(e);
        const double cross = 2.0 * q * d[b] * e * powT(e - 1);
        H(kT, idx[a]) += cross;
        H(idx[a], kT) += cross;
        H(kT, kT) += q * d[a] * d[b] * e * (e - 1) * powT(e - 2);
      }
  }
  Eigen::Map<Eigen::Matrix<double, 13, 13, Eigen::RowMajor>> out(block);
  out = H;
}

void MsProblem::hessianValues(const double* x, double sigma, const double* lambda, double* values) const {
  Scratch& sc = *scratch_;
  double block[169];
  for (int k = 0; k < numSegments(); ++k) {
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    evalSegment(x, k, sc.nodes.data());
    const Vec2 start = evalPos(s.start, x);
    for (int r = s.row_begin; r < s.row_end; ++r) {
      const Row& row = rows_[static_cast<std::size_t>(r)];
      if (row.kind != RowKind::kEsdf) continue;
      esdfBilinear(map_.planes[static_cast<std::size_t>(s.plane)].grid, start + sc.nodes[static_cast<std::size_t>(row.node)].integral,
                   &sc.frozen[static_cast<std::size_t>(r)]);
    }
    segmentHessian(x, k, sigma, lambda, sc.nodes.data(), block);
    Mat13 H = Eigen::Map<const Eigen::Matrix<double, 13, 13, Eigen::RowMajor>>(block);
    H = 0.5 * (H + H.transpose()).eval();
    // Each segment's block with its negative eigenvalues flipped (|λ|, as in saddle-free
    // Newton): the sum is then positive semidefinite and Ipopt needs no inertia correction
    // (one factorisation per iteration, no heavy damping of the step). Clipping them to 0
    // instead stalls the spiral queries at the iteration limit.
    if (config_.convex_hessian) flipNegativeEigenvalues(&H);
    double* v = values + s.hess_begin;
    for (int a = 0; a < 13; ++a)
      for (int b = 0; b <= a; ++b) *v++ = H(a, b);
  }
}

}  // namespace planemap::runtime
