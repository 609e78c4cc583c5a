#include "planemap/runtime/ms_problem.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planemap/common/geometry.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/speed_limit.hpp"
#include "quintic_hermite.hpp"

namespace planemap::runtime {

using Vec13 = Eigen::Matrix<double, 13, 1>;

namespace {
constexpr double kInf = 1e19;  // Ipopt's default "no bound"
constexpr int kTheta[6] = {0, 1, 2, 6, 7, 8};
constexpr int kArc[6] = {3, 4, 5, 9, 10, 11};
constexpr int kT = 12;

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

struct MsProblem::NodeEval {
  double theta, omega, v, a;
  double arc_delta;  // s at the segment's end minus s at its start
  Vec13 d_theta, d_omega, d_v, d_a;
  Vec2 q;                                 // the integrand ṡ (cos, sin)(θ − Δθ) at this node
  Eigen::Matrix<double, 2, 13> d_q;
  Vec2 integral;                          // ∫ from the segment start to this node (even nodes)
  Eigen::Matrix<double, 2, 13> d_integral;
};

MsProblem::MsProblem(const Map& map, MsProblemSpec spec, const RobotLimits& limits, const OptimizerConfig& config)
    : map_(map), spec_(std::move(spec)), limits_(limits), config_(config) {
  const std::size_t parts = spec_.planes.size();
  if (parts == 0 || spec_.segments_per_part.size() != parts || spec_.connections.size() + 1 != parts)
    throw std::invalid_argument("MsProblem: planes, connections and segments_per_part do not agree");
  if (config_.simpson_intervals < 2 || config_.simpson_intervals % 2)
    throw std::invalid_argument("MsProblem: simpson_intervals must be even and at least 2");
  int M = 0;
  for (int n : spec_.segments_per_part) {
    if (n < 1) throw std::invalid_argument("MsProblem: every part needs a segment");
    M += n;
  }
  num_knots_ = M + 1;
  int next = 6 * num_knots_ + M;
  // Which knots have free positions: not the start, not the goal, not a plane switch.
  knot_pos_var_.assign(static_cast<std::size_t>(num_knots_), -1);
  std::vector<int> knot_switch(static_cast<std::size_t>(num_knots_), -1);
  {
    int k = 0;
    for (std::size_t p = 0; p < parts; ++p) {
      k += spec_.segments_per_part[p];
      if (p + 1 < parts) knot_switch[static_cast<std::size_t>(k)] = static_cast<int>(p);
    }
  }
  for (int k = 1; k < M; ++k) {
    if (knot_switch[static_cast<std::size_t>(k)] >= 0) continue;
    knot_pos_var_[static_cast<std::size_t>(k)] = next;
    next += 2;
  }
  eta_base_ = next;
  num_vars_ = next + static_cast<int>(parts) - 1;
  order_key_.assign(static_cast<std::size_t>(num_vars_), 0.0);
  for (int kn = 0; kn < num_knots_; ++kn) {
    for (int c = 0; c < 6; ++c) order_key_[static_cast<std::size_t>(knotVar(kn, c))] = 4.0 * kn + 1;
    if (kn < M) order_key_[static_cast<std::size_t>(durationVar(kn))] = 4.0 * kn + 2;
    if (knot_pos_var_[static_cast<std::size_t>(kn)] >= 0)
      for (int c = 0; c < 2; ++c) order_key_[static_cast<std::size_t>(knot_pos_var_[static_cast<std::size_t>(kn)] + c)] = 4.0 * kn;
    if (knot_switch[static_cast<std::size_t>(kn)] >= 0) order_key_[static_cast<std::size_t>(etaVar(knot_switch[static_cast<std::size_t>(kn)]))] = 4.0 * kn;
  }

  auto switchRef = [&](int sw, int plane) {
    const Connection& c = map_.connections.at(static_cast<std::size_t>(spec_.connections[static_cast<std::size_t>(sw)]));
    const Isometry3 inv = map_.planes[static_cast<std::size_t>(plane)].world_from_plane.inverse();
    const Vec2 l0 = (inv * c.endpoint0).head<2>(), l1 = (inv * c.endpoint1).head<2>();
    PosRef r;
    r.c = l0;
    r.A.col(0) = l1 - l0;
    r.var[0] = etaVar(sw);
    r.nvar = 1;
    return r;
  };
  auto freeRef = [&](int knot) {
    PosRef r;
    r.A.setIdentity();
    r.var[0] = knot_pos_var_[static_cast<std::size_t>(knot)];
    r.var[1] = r.var[0] + 1;
    r.nvar = 2;
    return r;
  };
  int k = 0;
  for (std::size_t p = 0; p < parts; ++p) {
    const int plane = spec_.planes[p];
    const Plane& pl = map_.planes.at(static_cast<std::size_t>(plane));
    for (int j = 0; j < spec_.segments_per_part[p]; ++j, ++k) {
      Segment s;
      s.plane = plane;
      s.yaw_offset = planeYawOffset(pl.world_from_plane);
      s.inclination = pl.inclination_rad;
      s.stair = pl.kind == PlaneKind::kStair;
      if (k == 0) s.start.c = spec_.start_xy;
      else if (j == 0) s.start = switchRef(static_cast<int>(p) - 1, plane), s.starts_part = true;
      else s.start = freeRef(k);
      if (k == M - 1) s.end.c = spec_.goal_xy;
      else if (j + 1 == spec_.segments_per_part[p]) s.end = switchRef(static_cast<int>(p), plane);
      else s.end = freeRef(k + 1);
      for (int i = 0; i < 12; ++i) s.local.push_back(6 * k + i);
      s.local.push_back(durationVar(k));
      for (int i = 0; i < s.start.nvar; ++i) s.local.push_back(s.start.var[i]);
      for (int i = 0; i < s.end.nvar; ++i) s.local.push_back(s.end.var[i]);
      segments_.push_back(std::move(s));
    }
  }
  // Rows.
  const int N = config_.simpson_intervals;
  for (int i = 0; i <= N; ++i)
    for (int m = 0; m < 3; ++m)
      node_rows_.push_back(QuinticHermite::derivativeRow(QuinticHermite::get().H, static_cast<double>(i) / N, m));
  for (int seg = 0; seg < M; ++seg) {
    const Segment& s = segments_[static_cast<std::size_t>(seg)];
    const int all = static_cast<int>(s.local.size()), with_start = 13 + s.start.nvar;
    rows_.push_back({RowKind::kShooting, seg, N, 0, 0, all});
    rows_.push_back({RowKind::kShooting, seg, N, 1, 0, all});
    rows_.push_back({RowKind::kArcLength, seg, N, 0, 0, 13});
    if (s.starts_part) rows_.push_back({RowKind::kEsdf, seg, 0, 0, 0, with_start});
    for (int i = 2; i <= N; i += 2) rows_.push_back({RowKind::kEsdf, seg, i, 0, 0, with_start});
    // Node 0 repeats the previous segment's last node, except at the start (whose
    // acceleration is free) and where a plane's part begins (the switch point obeys both
    // planes' limits).
    for (int i = s.starts_part || seg == 0 ? 0 : 1; i <= N; ++i) {
      if (i % config_.dynamics_node_stride != 0 && i != N) continue;
      for (int c = 0; c < 4; ++c) rows_.push_back({RowKind::kCoupling, seg, i, c, 0, 13});
      rows_.push_back({RowKind::kAccel, seg, i, 0, 0, 13});
      if (s.stair) rows_.push_back({RowKind::kStair, seg, i, 0, 0, 13});
    }
  }
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    Segment& seg = segments_[static_cast<std::size_t>(rows_[r].segment)];
    if (r == 0 || rows_[r - 1].segment != rows_[r].segment) seg.row_begin = static_cast<int>(r);
    seg.row_end = static_cast<int>(r) + 1;
    rows_[r].jac_begin = static_cast<int>(jac_cols_.size());
    const Segment& s = segments_[static_cast<std::size_t>(rows_[r].segment)];
    for (int i = 0; i < rows_[r].nlocal; ++i) {
      jac_rows_.push_back(static_cast<int>(r));
      jac_cols_.push_back(s.local[static_cast<std::size_t>(i)]);
    }
  }
  buildHessianStructure();
}

void MsProblem::buildHessianStructure() {
  for (Segment& s : segments_) {
    s.hess_begin = static_cast<int>(hess_rows_.size());
    // Only the 13 dynamics variables: the start and end positions enter every row linearly
    // with a constant gradient (see hessianValues), so their rows and columns are zero.
    for (std::size_t a = 0; a < 13; ++a)
      for (std::size_t b = 0; b <= a; ++b) {
        hess_rows_.push_back(std::max(s.local[a], s.local[b]));
        hess_cols_.push_back(std::min(s.local[a], s.local[b]));
      }
  }
}

void MsProblem::etaRange(int sw, double* lo, double* hi) const {
  const std::size_t w = static_cast<std::size_t>(sw);
  const Connection& c = map_.connections.at(static_cast<std::size_t>(spec_.connections.at(w)));
  switchGate(map_.planes.at(static_cast<std::size_t>(spec_.planes.at(w))).world_from_plane,
             map_.planes.at(static_cast<std::size_t>(spec_.planes.at(w + 1))).world_from_plane, c.endpoint0, c.endpoint1,
             config_.max_switch_gap_m, lo, hi);
}

void MsProblem::bounds(double* xl, double* xu, double* gl, double* gu) const {
  std::fill(xl, xl + num_vars_, -kInf);
  std::fill(xu, xu + num_vars_, kInf);
  auto fix = [&](int i, double v) { xl[i] = xu[i] = v; };
  fix(knotVar(0, 0), spec_.start_theta);
  fix(knotVar(0, 1), spec_.start_omega);
  fix(knotVar(0, 3), 0.0);
  fix(knotVar(0, 4), spec_.start_v);
  const int last = num_knots_ - 1;
  fix(knotVar(last, 0), spec_.goal_theta);
  fix(knotVar(last, 1), 0.0);
  fix(knotVar(last, 2), 0.0);
  fix(knotVar(last, 4), 0.0);
  fix(knotVar(last, 5), 0.0);
  for (int k = 0; k < numSegments(); ++k) {
    xl[durationVar(k)] = config_.min_segment_duration_s;
    xu[durationVar(k)] = config_.max_segment_duration_s;
  }
  // The crossing points stay where the two planes meet (a seam's planes part towards its ends).
  for (std::size_t sw = 0; sw + 1 < spec_.planes.size(); ++sw) {
    etaRange(static_cast<int>(sw), &xl[etaVar(static_cast<int>(sw))], &xu[etaVar(static_cast<int>(sw))]);
  }
  const double in = 1.0 - config_.constraint_margin;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    switch (rows_[r].kind) {
      case RowKind::kShooting: gl[r] = 0.0, gu[r] = 0.0; break;
      case RowKind::kArcLength: gl[r] = -config_.max_segment_length_m, gu[r] = config_.max_segment_length_m; break;
      case RowKind::kEsdf: gl[r] = 1.0 + config_.clearance_margin_m / limits_.safety_distance_m, gu[r] = kInf; break;
      case RowKind::kCoupling: gl[r] = -kInf, gu[r] = in; break;
      case RowKind::kAccel: gl[r] = -in, gu[r] = in; break;
      case RowKind::kStair: gl[r] = -kInf, gu[r] = in; break;
    }
  }
}

Vec2 MsProblem::evalPos(const PosRef& ref, const double* x) const {
  Vec2 p = ref.c;
  for (int i = 0; i < ref.nvar; ++i) p += ref.A.col(i) * x[ref.var[i]];
  return p;
}

Vec2 MsProblem::segmentEnd(const double* x, int k) const { return evalPos(segments_[static_cast<std::size_t>(k)].end, x); }

void MsProblem::evalSegment(const double* x, int k, std::vector<NodeEval>* nodes) const {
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
  nodes->resize(static_cast<std::size_t>(N + 1));
  for (int i = 0; i <= N; ++i) {
    NodeEval& n = (*nodes)[static_cast<std::size_t>(i)];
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
  (*nodes)[0].integral.setZero();
  (*nodes)[0].d_integral.setZero();
  for (int i = 2; i <= N; i += 2) {
    const NodeEval &na = (*nodes)[static_cast<std::size_t>(i - 2)], &nb = (*nodes)[static_cast<std::size_t>(i - 1)];
    NodeEval& n = (*nodes)[static_cast<std::size_t>(i)];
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
  std::vector<NodeEval> nodes;
  double grad[32];
  for (int k = 0; k < numSegments(); ++k) {
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    evalSegment(x, k, &nodes);
    const Vec2 start = evalPos(s.start, x), end = evalPos(s.end, x);
    for (int r = s.row_begin; r < s.row_end; ++r) {
      const Row& row = rows_[static_cast<std::size_t>(r)];
      double value = 0.0;
      evalRow(row, nodes[static_cast<std::size_t>(row.node)], start, end, &value, grad, nullptr);
      if (g) g[r] = value;
      if (jac) std::copy(grad, grad + row.nlocal, jac + row.jac_begin);
    }
  }
}

void MsProblem::segmentLagrangianGradient(const double* x, int k, double sigma, const double* lambda,
                                          const std::vector<Vec2>* frozen, const std::vector<NodeEval>& nodes,
                                          double* out) const {
  const Segment& s = segments_[static_cast<std::size_t>(k)];
  const int n = static_cast<int>(s.local.size());
  std::fill(out, out + n, 0.0);
  double obj_grad[13];
  segmentObjective(x, k, obj_grad);
  for (int i = 0; i < 13; ++i) out[i] = sigma * obj_grad[i];
  const Vec2 start = evalPos(s.start, x), end = evalPos(s.end, x);
  double grad[32];
  for (int r = s.row_begin; r < s.row_end; ++r) {
    const Row& row = rows_[static_cast<std::size_t>(r)];
    double value = 0.0;
    const Vec2* fz = frozen && row.kind == RowKind::kEsdf ? &(*frozen)[static_cast<std::size_t>(r)] : nullptr;
    evalRow(row, nodes[static_cast<std::size_t>(row.node)], start, end, &value, grad, fz);
    for (int i = 0; i < row.nlocal; ++i) out[i] += lambda[r] * grad[i];
  }
}

void MsProblem::hessianStructure(int* rows, int* cols) const {
  std::copy(hess_rows_.begin(), hess_rows_.end(), rows);
  std::copy(hess_cols_.begin(), hess_cols_.end(), cols);
}

void MsProblem::nodeCurvatures(const double* x, int k, const double* lambda, const std::vector<Vec2>& frozen,
                               const std::vector<NodeEval>& nodes,
                               std::vector<Eigen::Matrix2d, Eigen::aligned_allocator<Eigen::Matrix2d>>* out) const {
  const Segment& s = segments_[static_cast<std::size_t>(k)];
  const int N = config_.simpson_intervals;
  const double h = x[durationVar(k)] / (3.0 * N);
  out->assign(nodes.size(), Eigen::Matrix2d::Zero());
  // κ_j: what the Lagrangian's shooting and ESDF rows weigh node j's integrand q_j with (the
  // integral to node i is h Σ_{j ≤ i} w_j q_j with Simpson's weights 1, 4, 2, ..., 4, 1).
  std::vector<Vec2> kappa(nodes.size(), Vec2::Zero());
  auto weight = [](int j, int i) { return j == 0 || j == i ? 1.0 : (j % 2 ? 4.0 : 2.0); };
  const double sin_s = std::sin(limits_.stair_heading_max_rad), sin_s2 = sin_s * sin_s;
  for (int r = s.row_begin; r < s.row_end; ++r) {
    const Row& row = rows_[static_cast<std::size_t>(r)];
    const double lam = lambda[r];
    const int i = row.node;
    const NodeEval& n = nodes[static_cast<std::size_t>(i)];
    const double phi = n.theta - s.yaw_offset;
    switch (row.kind) {
      case RowKind::kShooting:
        for (int j = 0; j <= N; ++j) kappa[static_cast<std::size_t>(j)][row.variant] -= lam * h * weight(j, N);
        break;
      case RowKind::kEsdf: {
        if (i == 0) break;  // the integral to node 0 is zero
        const Vec2 c = (lam * h / limits_.safety_distance_m) * frozen[static_cast<std::size_t>(r)];
        for (int j = 0; j <= i; ++j) kappa[static_cast<std::size_t>(j)] += weight(j, i) * c;
        break;
      }
      case RowKind::kCoupling: {
        // ±ω/ω_M ± v/V(ψ): linear in ω; in (θ, v) the second derivatives of v/V(ψ), ψ = φ
        // forward and φ + π backward.
        const bool forward = row.variant < 2;
        double dV = 0.0, d2V = 0.0;
        const double V = speedLimit(limits_, s.inclination, forward ? phi : phi + M_PI, &dV, &d2V);
        const double inv1 = -dV / (V * V), inv2 = -d2V / (V * V) + 2.0 * dV * dV / (V * V * V);
        const double sl = forward ? lam : -lam;
        Eigen::Matrix2d& C = (*out)[static_cast<std::size_t>(i)];
        C(0, 0) += sl * n.v * inv2;
        C(0, 1) += sl * inv1;
        C(1, 0) += sl * inv1;
        break;
      }
      case RowKind::kStair:
        (*out)[static_cast<std::size_t>(i)](0, 0) += lam * 2.0 * std::cos(2.0 * phi) / sin_s2;
        break;
      case RowKind::kAccel:
      case RowKind::kArcLength: break;  // linear in the data
    }
  }
  // q = v (cos φ, sin φ): ∂²q_x/∂(θ, v)² = [[−v cos, −sin], [−sin, 0]], ∂²q_y = [[−v sin, cos], [cos, 0]].
  for (std::size_t j = 0; j < nodes.size(); ++j) {
    const double phi = nodes[j].theta - s.yaw_offset, c = std::cos(phi), sn = std::sin(phi), v = nodes[j].v;
    Eigen::Matrix2d& C = (*out)[j];
    C(0, 0) += -v * (kappa[j].x() * c + kappa[j].y() * sn);
    const double cross = -kappa[j].x() * sn + kappa[j].y() * c;
    C(0, 1) += cross;
    C(1, 0) += cross;
  }
}

void MsProblem::hessianValues(const double* x, double sigma, const double* lambda, double* values) const {
  std::vector<double> xs(x, x + num_vars_);
  std::vector<NodeEval> nodes, moved;  // segment k's nodes at x, and with its duration moved
  double plus[32], minus[32];
  using Mat13 = Eigen::Matrix<double, 13, 13>;
  Mat13 H;
  Eigen::SelfAdjointEigenSolver<Mat13> eig;
  // The ESDF's own gradient is held at its value at x: the bilinear field is piecewise, its
  // curvature jumps between cells, and a difference across a cell edge would be meaningless.
  // Those rows contribute ∇E · ∇²P (the curvature of the integrated position) and nothing else.
  std::vector<Vec2> frozen(rows_.size(), Vec2::Zero());
  std::vector<Eigen::Matrix2d, Eigen::aligned_allocator<Eigen::Matrix2d>> curvature;
  const QuinticHermite& qh = QuinticHermite::get();
  for (int k = 0; k < numSegments(); ++k) {
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    evalSegment(x, k, &nodes);
    const Vec2 start = evalPos(s.start, x);
    for (int r = s.row_begin; r < s.row_end; ++r) {
      const Row& row = rows_[static_cast<std::size_t>(r)];
      if (row.kind != RowKind::kEsdf) continue;
      esdfBilinear(map_.planes[static_cast<std::size_t>(s.plane)].grid, start + nodes[static_cast<std::size_t>(row.node)].integral,
                   &frozen[static_cast<std::size_t>(r)]);
    }
    H.setZero();
    // For a fixed duration every node quantity is linear in the segment's Hermite data, so the
    // data-data block is exact from the chain rule: Σ over nodes Jᵀ C J with J the gradients
    // of (θ, v) at the node and C the Lagrangian's curvature in them (nodeCurvatures), plus the
    // jerk objective's quadratic form. Only the duration's row and column are differenced
    // (two gradient evaluations, three with central differences). The segment's start and end
    // positions (free knots, crossing points) enter every row linearly with a constant
    // gradient (the shooting rows as ± A, the ESDF rows through the frozen field gradient), so
    // their rows and columns are zero and the block is the 13 dynamics variables'.
    const bool central = config_.central_differences;
    const std::size_t gT = static_cast<std::size_t>(s.local[kT]);
    const double hT = (central ? 1e-5 : 1e-6) * std::max(1.0, std::abs(x[gT]));
    xs[gT] = x[gT] + hT;
    evalSegment(xs.data(), k, &moved);
    segmentLagrangianGradient(xs.data(), k, sigma, lambda, &frozen, moved, plus);
    if (central) {
      xs[gT] = x[gT] - hT;
      evalSegment(xs.data(), k, &moved);
      segmentLagrangianGradient(xs.data(), k, sigma, lambda, &frozen, moved, minus);
    } else {
      segmentLagrangianGradient(x, k, sigma, lambda, &frozen, nodes, minus);
    }
    xs[gT] = x[gT];
    for (int i = 0; i < 13; ++i) H(i, kT) = H(kT, i) = (plus[i] - minus[i]) / (central ? 2.0 * hT : hT);
    nodeCurvatures(x, k, lambda, frozen, nodes, &curvature);
    Eigen::Matrix<double, 12, 12> dd = Eigen::Matrix<double, 12, 12>::Zero();
    Eigen::Matrix<double, 12, 2> J;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      J.col(0) = nodes[i].d_theta.head<12>();
      J.col(1) = nodes[i].d_v.head<12>();
      const Eigen::Matrix<double, 12, 2> JC = J * curvature[i];
      dd.noalias() += JC.lazyProduct(J.transpose());  // coefficient-wise: GEMM is slower at this size
    }
    const double T = x[gT], T5 = std::pow(T, -5.0);
    const Vec6 diag = scaleDiag(T);
    for (int ch = 0; ch < 2; ++ch) {
      const int* idx = ch == 0 ? kTheta : kArc;
      const double w = sigma * 2.0 * T5 * (ch == 0 ? config_.jerk_weight_yaw : config_.jerk_weight_arc);
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) dd(idx[a], idx[b]) += w * diag[a] * qh.jerk_Q(a, b) * diag[b];
    }
    H.topLeftCorner<12, 12>() = dd;
    H = 0.5 * (H + H.transpose()).eval();
    if (config_.convex_hessian) {
      // Each segment's block with its negative eigenvalues flipped (|λ|, as in saddle-free
      // Newton): the sum is then positive semidefinite and Ipopt needs no inertia correction
      // (one factorisation per iteration, no heavy damping of the step). Clipping them to 0
      // instead stalls the spiral queries at the iteration limit.
      eig.compute(H);
      const Mat13 VL = eig.eigenvectors() * eig.eigenvalues().cwiseAbs().asDiagonal();
      H = VL.lazyProduct(eig.eigenvectors().transpose());
    }
    double* v = values + s.hess_begin;
    for (int a = 0; a < 13; ++a)
      for (int b = 0; b <= a; ++b) *v++ = H(a, b);
  }
}

void MsProblem::jacobianStructure(int* rows, int* cols) const {
  std::copy(jac_rows_.begin(), jac_rows_.end(), rows);
  std::copy(jac_cols_.begin(), jac_cols_.end(), cols);
}

Trajectory MsProblem::trajectory(const double* x) const {
  const QuinticHermite& q = QuinticHermite::get();
  std::vector<TrajectorySegment> out;
  double t0 = 0.0;
  for (int k = 0; k < numSegments(); ++k) {
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    const double T = x[durationVar(k)];
    TrajectorySegment ts;
    ts.plane = s.plane;
    ts.t0 = t0;
    ts.duration = T;
    Vec6 dth, ds;
    for (int j = 0; j < 3; ++j) {
      dth[j] = x[6 * k + j], dth[3 + j] = x[6 * k + 6 + j];
      ds[j] = x[6 * k + 3 + j], ds[3 + j] = x[6 * k + 9 + j];
    }
    const Vec6 a_th = q.H * scaleData(dth, T), a_s = q.H * scaleData(ds, T);
    for (int j = 0; j < 6; ++j) {
      const double scale = std::pow(T, -j);
      ts.theta[j] = a_th[j] * scale;
      ts.arc[j] = a_s[j] * scale;
    }
    ts.start_xy = evalPos(s.start, x);
    ts.yaw_offset = s.yaw_offset;
    ts.world_from_plane = map_.planes[static_cast<std::size_t>(s.plane)].world_from_plane;
    out.push_back(ts);
    t0 += T;
  }
  return Trajectory(std::move(out), config_.simpson_intervals);
}

}  // namespace planemap::runtime
