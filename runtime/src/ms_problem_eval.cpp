// MsProblem's values and first derivatives: the node quantities of a segment (linear in its
// Hermite data, monomials in its duration), the objective and the constraint rows.
#include <cmath>

#include "ms_nodes.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/speed_limit.hpp"
#include "quintic_hermite.hpp"

namespace planemap::runtime {
namespace {

/// q = T^-m g·S(T)d and its gradient over the 6 data (scattered into `idx`) and T.
double scaled(const Vec6& g, int m, const Vec6& Sd, const Vec6& Sp, const Vec6& diag, double T, const int* idx,
              Vec13* grad) {
  const double Tm = m == 0 ? 1.0 : (m == 1 ? 1.0 / T : 1.0 / (T * T));
  const double base = g.dot(Sd);
  grad->setZero();
  for (int j = 0; j < 6; ++j) (*grad)[idx[j]] = Tm * g[j] * diag[j];
  (*grad)[kT] = -m * Tm / T * base + Tm * g.dot(Sp);
  return Tm * base;
}

}  // namespace

void MsProblem::evalSegment(const double* x, int k, NodeEval* nodes) const {
  const int N = config_.simpson_intervals;
  const double T = x[durationVar(k)];
  Vec6 dth, ds;
  for (int j = 0; j < 3; ++j) {
    dth[j] = x[6 * k + j], dth[3 + j] = x[6 * k + 6 + j];
    ds[j] = x[6 * k + 3 + j], ds[3 + j] = x[6 * k + 9 + j];
  }
  const Vec6 diag = scaleDiag(T);
  const Vec6 Sth = scaleData(dth, T), Pth = scaleDataDT(dth, T);
  const Vec6 Ss = scaleData(ds, T), Ps = scaleDataDT(ds, T);
  const double yaw_offset = segments_[static_cast<std::size_t>(k)].yaw_offset;
  for (int i = 0; i <= N; ++i) {
    NodeEval& n = nodes[i];
    n.arc_delta = ds[3] - ds[0];
    const Vec6& g0 = node_rows_[static_cast<std::size_t>(3 * i)];
    const Vec6& g1 = node_rows_[static_cast<std::size_t>(3 * i + 1)];
    const Vec6& g2 = node_rows_[static_cast<std::size_t>(3 * i + 2)];
    n.theta = scaled(g0, 0, Sth, Pth, diag, T, kTheta, &n.d_theta);
    n.omega = scaled(g1, 1, Sth, Pth, diag, T, kTheta, &n.d_omega);
    n.v = scaled(g1, 1, Ss, Ps, diag, T, kArc, &n.d_v);
    n.a = scaled(g2, 2, Ss, Ps, diag, T, kArc, &n.d_a);
    const double phi = n.theta - yaw_offset, c = std::cos(phi), s = std::sin(phi);
    n.q = n.v * Vec2(c, s);
    n.d_q.row(0) = c * n.d_v.transpose() - n.v * s * n.d_theta.transpose();
    n.d_q.row(1) = s * n.d_v.transpose() + n.v * c * n.d_theta.transpose();
  }
  // Cumulative composite Simpson at the even nodes.
  Vec2 sum = Vec2::Zero();
  Eigen::Matrix<double, 2, 13> dsum = Eigen::Matrix<double, 2, 13>::Zero();
  const double h = T / (3.0 * N), dh = 1.0 / (3.0 * N);
  nodes[0].integral.setZero();
  nodes[0].d_integral.setZero();
  for (int i = 2; i <= N; i += 2) {
    const NodeEval &na = nodes[i - 2], &nb = nodes[i - 1];
    NodeEval& n = nodes[i];
    sum += na.q + 4.0 * nb.q + n.q;
    dsum += na.d_q + 4.0 * nb.d_q + n.d_q;
    n.integral = h * sum;
    n.d_integral = h * dsum;
    n.d_integral.col(kT) += dh * sum;
  }
}

double MsProblem::segmentObjective(const double* x, int k, double* grad13) const {
  const QuinticHermite& q = QuinticHermite::get();
  const double T = x[durationVar(k)];
  const double T5 = std::pow(T, -5.0);
  const Vec6 diag = scaleDiag(T);
  double J = config_.time_weight * T;
  if (grad13) {
    std::fill(grad13, grad13 + 13, 0.0);
    grad13[kT] = config_.time_weight;
  }
  for (int ch = 0; ch < 2; ++ch) {
    const int* idx = ch == 0 ? kTheta : kArc;
    const double w = ch == 0 ? config_.jerk_weight_yaw : config_.jerk_weight_arc;
    Vec6 d;
    for (int j = 0; j < 6; ++j) d[j] = x[6 * k + idx[j]];
    const Vec6 Sd = scaleData(d, T), Sp = scaleDataDT(d, T);
    const Vec6 QSd = q.jerk_Q * Sd;
    const double quad = Sd.dot(QSd);
    J += w * T5 * quad;
    if (!grad13) continue;
    for (int j = 0; j < 6; ++j) grad13[idx[j]] += w * 2.0 * T5 * diag[j] * QSd[j];
    grad13[kT] += w * (-5.0 * T5 / T * quad + 2.0 * T5 * QSd.dot(Sp));
  }
  return J;
}

double MsProblem::objective(const double* x, double* gradient) const {
  if (gradient) std::fill(gradient, gradient + num_vars_, 0.0);
  double J = 0.0, g13[13];
  for (int k = 0; k < numSegments(); ++k) {
    J += segmentObjective(x, k, gradient ? g13 : nullptr);
    if (!gradient) continue;
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    for (int i = 0; i < 13; ++i) gradient[s.local[static_cast<std::size_t>(i)]] += g13[i];
  }
  return J;
}

void MsProblem::evalRow(const Row& row, const NodeEval& n, const Vec2& start, const Vec2& end, double* value,
                        double* grad, const Vec2* frozen_esdf_gradient) const {
  const Segment& s = segments_[static_cast<std::size_t>(row.segment)];
  Eigen::Map<Eigen::Matrix<double, 1, Eigen::Dynamic>> gr(grad, row.nlocal);
  gr.setZero();
  switch (row.kind) {
    case RowKind::kShooting: {
      const int c = row.variant;
      *value = end[c] - start[c] - n.integral[c];
      gr.head<13>() = -n.d_integral.row(c);
      for (int i = 0; i < s.start.nvar; ++i) gr[13 + i] -= s.start.A(c, i);
      for (int i = 0; i < s.end.nvar; ++i) gr[13 + s.start.nvar + i] += s.end.A(c, i);
      break;
    }
    case RowKind::kEsdf: {
      Vec2 de;
      const double e = esdfBilinear(map_.planes[static_cast<std::size_t>(s.plane)].grid, start + n.integral, &de);
      if (frozen_esdf_gradient) de = *frozen_esdf_gradient;
      *value = e / limits_.safety_distance_m;
      gr.head<13>() = de.transpose() * n.d_integral / limits_.safety_distance_m;
      for (int i = 0; i < s.start.nvar; ++i) gr[13 + i] = de.dot(s.start.A.col(i)) / limits_.safety_distance_m;
      break;
    }
    case RowKind::kCoupling: {
      const double phi = n.theta - s.yaw_offset;
      const bool forward = row.variant < 2;
      const double sign_w = (row.variant % 2 == 0) ? 1.0 : -1.0, sign_v = forward ? 1.0 : -1.0;
      double dV = 0.0;
      const double V = speedLimit(limits_, s.inclination, forward ? phi : phi + M_PI, &dV);
      *value = sign_w * n.omega / limits_.omega_max_radps + sign_v * n.v / V;
      gr.head<13>() = (sign_w / limits_.omega_max_radps) * n.d_omega.transpose() + (sign_v / V) * n.d_v.transpose() -
                      (sign_v * n.v * dV / (V * V)) * n.d_theta.transpose();
      break;
    }
    case RowKind::kArcLength:  // s_{k+1} - s_k, linear
      *value = n.arc_delta;
      gr[3] = -1.0;
      gr[9] = 1.0;
      break;
    case RowKind::kAccel:
      *value = n.a / limits_.accel_max_mps2;
      gr.head<13>() = n.d_a.transpose() / limits_.accel_max_mps2;
      break;
    case RowKind::kStair: {
      const double sin_s = std::sin(limits_.stair_heading_max_rad), sin_s2 = sin_s * sin_s;
      const double phi = n.theta - s.yaw_offset, sp = std::sin(phi), cp = std::cos(phi);
      *value = sp * sp / sin_s2;
      gr.head<13>() = (2.0 * sp * cp / sin_s2) * n.d_theta.transpose();
      break;
    }
  }
}

void MsProblem::constraints(const double* x, double* g, double* jac) const {
  NodeEval* nodes = scratch_->nodes.data();
  double grad[32];
  for (int k = 0; k < numSegments(); ++k) {
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    evalSegment(x, k, nodes);
    const Vec2 start = evalPos(s.start, x), end = evalPos(s.end, x);
    for (int r = s.row_begin; r < s.row_end; ++r) {
      const Row& row = rows_[static_cast<std::size_t>(r)];
      double value = 0.0;
      evalRow(row, nodes[row.node], start, end, &value, grad, nullptr);
      if (g) g[r] = value;
      if (jac) std::copy(grad, grad + row.nlocal, jac + row.jac_begin);
    }
  }
}

}  // namespace planemap::runtime
