#include "planemap/runtime/ms_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planemap/common/geometry.hpp"
#include "ms_nodes.hpp"
#include "quintic_hermite.hpp"

namespace planemap::runtime {

namespace {
constexpr double kInf = 1e19;  // Ipopt's default "no bound"
}  // namespace

MsProblem::MsProblem(const Map& map, MsProblemSpec spec, const RobotLimits& limits, const OptimizerConfig& config)
    : map_(map), spec_(std::move(spec)), limits_(limits), config_(config) {
  const std::size_t parts = spec_.planes.size();
  if (parts == 0 || spec_.segments_per_part.size() != parts || spec_.connections.size() + 1 != parts)
    throw std::invalid_argument("MsProblem: planes, connections and segments_per_part do not agree");
  if (config_.simpson_intervals < 2 || config_.simpson_intervals % 2 || config_.simpson_intervals > kMaxSimpsonIntervals)
    throw std::invalid_argument("MsProblem: simpson_intervals must be even, at least 2 and at most kMaxSimpsonIntervals");
  int M = 0;
  for (int n : spec_.segments_per_part) {
    if (n < 1) throw std::invalid_argument("MsProblem: every part needs a segment");
    M += n;
  }
  if (!spec_.clearance_floor_m.empty() && spec_.clearance_floor_m.size() != static_cast<std::size_t>(M))
    throw std::invalid_argument("MsProblem: clearance_floor_m needs one entry per segment");
  if (!spec_.max_length_m.empty() && spec_.max_length_m.size() != static_cast<std::size_t>(M))
    throw std::invalid_argument("MsProblem: max_length_m needs one entry per segment");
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
    // Node 0 repeats the previous segment's last node, except where a plane's part begins (the
    // switch point obeys both planes' limits) and at the start, whose acceleration is free:
    // there only the acceleration row, the start's heading, yaw rate and speed being given (a
    // row of them alone is a constant, which Ipopt cannot move and whose multiplier diverges
    // when the start sits on the limit).
    for (int i = s.starts_part || seg == 0 ? 0 : 1; i <= N; ++i) {
      if (i % config_.dynamics_node_stride != 0 && i != N) continue;
      const bool given = seg == 0 && i == 0;
      if (!given)
        for (int c = 0; c < 4; ++c) rows_.push_back({RowKind::kCoupling, seg, i, c, 0, 13});
      rows_.push_back({RowKind::kAccel, seg, i, 0, 0, 13});
      if (s.stair && !given) rows_.push_back({RowKind::kStair, seg, i, 0, 0, 13});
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
  scratch_ = std::make_unique<Scratch>();
  scratch_->nodes.resize(static_cast<std::size_t>(N + 1));
  scratch_->frozen.resize(rows_.size());
  scratch_->x.resize(static_cast<std::size_t>(num_vars_));
}

MsProblem::~MsProblem() = default;
MsProblem::MsProblem(MsProblem&&) noexcept = default;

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
      case RowKind::kArcLength: {
        double m = config_.max_segment_length_m;
        const std::size_t seg = static_cast<std::size_t>(rows_[r].segment);
        if (seg < spec_.max_length_m.size()) m = std::min(m, spec_.max_length_m[seg]);
        gl[r] = -m, gu[r] = m;
        break;
      }
      case RowKind::kEsdf: {
        gl[r] = 1.0 + config_.clearance_margin_m / limits_.safety_distance_m, gu[r] = kInf;
        const std::size_t seg = static_cast<std::size_t>(rows_[r].segment);
        if (seg < spec_.clearance_floor_m.size())
          gl[r] = std::min(gl[r], spec_.clearance_floor_m[seg] / limits_.safety_distance_m);
        break;
      }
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

void MsProblem::hessianStructure(int* rows, int* cols) const {
  std::copy(hess_rows_.begin(), hess_rows_.end(), rows);
  std::copy(hess_cols_.begin(), hess_cols_.end(), cols);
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
