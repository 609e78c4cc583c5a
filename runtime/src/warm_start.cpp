#include "warm_start.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace planemap::runtime {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

std::uint64_t rowKey(MsProblem::RowKind kind, int segment, int node, int variant) {
  return ((static_cast<std::uint64_t>(kind) * (1u << 20) + static_cast<std::uint64_t>(segment)) * 256u +
          static_cast<std::uint64_t>(node)) * 8u + static_cast<std::uint64_t>(variant);
}

/// Σ c_j τ^j and its first two derivatives.
void polynomial(const Eigen::Matrix<double, 6, 1>& c, double tau, double* p, double* dp, double* ddp) {
  *p = *dp = *ddp = 0.0;
  for (int j = 5; j >= 0; --j) {
    *ddp = *ddp * tau + 2.0 * *dp;
    *dp = *dp * tau + *p;
    *p = *p * tau + c[j];
  }
}

}  // namespace

bool shiftSpec(const WarmStart& w, const ShiftedStart& start, double min_t, MsProblemSpec* spec, Shift* shift) {
  const MsProblem& old = *w.problem;
  const MsProblemSpec& os = old.spec();
  const int M = old.numSegments();
  // The old segment the start falls in, and its part.
  int k = 0, part = 0, part_begin = 0;
  double t_begin = 0.0;
  for (; k < M; ++k) {
    const double T = w.x[u(old.durationVar(k))];
    if (start.t0 < t_begin + T || k + 1 == M) break;
    t_begin += T;
  }
  if (start.t0 < 0.0 || start.t0 > t_begin + w.x[u(old.durationVar(k))] + 1e-9) return false;
  while (part + 1 < static_cast<int>(os.segments_per_part.size()) && part_begin + os.segments_per_part[u(part)] <= k)
    part_begin += os.segments_per_part[u(part++)];
  const int part_end = part_begin + os.segments_per_part[u(part)];  // first segment after the part
  const double T = w.x[u(old.durationVar(k))], left = T - (start.t0 - t_begin);
  shift->first_part = part;
  shift->first_segment = k;
  shift->merged = left < 1.5 * min_t && k + 1 < part_end ? 1 : 0;
  shift->duration = shift->merged ? left + w.x[u(old.durationVar(k + 1))] : std::max(left, 1.05 * min_t);
  // The old trajectory's arc length and second derivatives at t0.
  const Trajectory traj = old.trajectory(w.x.data());
  const TrajectorySegment& seg = traj.segments()[u(k)];
  const double tau = std::clamp(start.t0 - seg.t0, 0.0, seg.duration);
  double th, dth, ddth, s, ds, dds;
  polynomial(seg.theta, tau, &th, &dth, &ddth);
  polynomial(seg.arc, tau, &s, &ds, &dds);
  shift->arc_at_t0 = s;
  shift->theta_acc = ddth;
  shift->arc_acc = dds;

  *spec = MsProblemSpec{};
  spec->planes.assign(os.planes.begin() + part, os.planes.end());
  spec->connections.assign(os.connections.begin() + part, os.connections.end());
  spec->segments_per_part.assign(os.segments_per_part.begin() + part, os.segments_per_part.end());
  spec->segments_per_part.front() = part_end - k - shift->merged;
  spec->start_xy = start.xy;
  spec->goal_xy = os.goal_xy;
  spec->start_theta = start.theta;
  spec->start_omega = start.omega;
  spec->start_v = start.v;
  spec->goal_theta = os.goal_theta;
  if (!os.clearance_floor_m.empty()) {  // the segments kept, the first one cut (merged with the next)
    spec->clearance_floor_m.assign(os.clearance_floor_m.begin() + k + shift->merged, os.clearance_floor_m.end());
    spec->clearance_floor_m.front() = std::min(os.clearance_floor_m[u(k)], os.clearance_floor_m[u(k + shift->merged)]);
  }
  if (!os.max_length_m.empty()) {
    spec->max_length_m.assign(os.max_length_m.begin() + k + shift->merged, os.max_length_m.end());
    spec->max_length_m.front() = os.max_length_m[u(k)] + (shift->merged ? os.max_length_m[u(k + 1)] : 0.0);
  }
  return spec->segments_per_part.front() >= 1;
}

IpoptStart shiftedPoint(const WarmStart& w, const Shift& sh, const ShiftedStart& start, const MsProblem& fresh) {
  const MsProblem& old = *w.problem;
  IpoptStart out;
  out.warm = true;
  const int n = fresh.numVariables();
  out.x.assign(u(n), 0.0);
  out.z_l.assign(u(n), 0.0);
  out.z_u.assign(u(n), 0.0);
  auto carry = [&](int to, int from) {
    out.x[u(to)] = w.x[u(from)];
    out.z_l[u(to)] = w.z_l[u(from)];
    out.z_u[u(to)] = w.z_u[u(from)];
  };
  auto oldKnot = [&](int j) { return sh.first_segment + sh.merged + j; };  // j ≥ 1
  auto oldSegment = [&](int j) { return j == 0 ? sh.first_segment : sh.first_segment + sh.merged + j; };
  for (int j = 0; j < fresh.numKnots(); ++j) {
    if (j == 0) {
      const double data[6] = {start.theta, start.omega, sh.theta_acc, 0.0, start.v, sh.arc_acc};
      for (int c = 0; c < 6; ++c) out.x[u(fresh.knotVar(0, c))] = data[c];
    } else {
      for (int c = 0; c < 6; ++c) carry(fresh.knotVar(j, c), old.knotVar(oldKnot(j), c));
      out.x[u(fresh.knotVar(j, 3))] -= sh.arc_at_t0;
    }
    const int p = fresh.positionVar(j), q = j > 0 ? old.positionVar(oldKnot(j)) : -1;
    if (p >= 0 && q >= 0) carry(p, q), carry(p + 1, q + 1);
  }
  for (int k = 0; k < fresh.numSegments(); ++k) {
    carry(fresh.durationVar(k), old.durationVar(oldSegment(k)));
    if (k == 0) out.x[u(fresh.durationVar(0))] = sh.duration;
  }
  for (int i = 0; i + 1 < static_cast<int>(fresh.spec().planes.size()); ++i) carry(fresh.etaVar(i), old.etaVar(i + sh.first_part));
  // Multipliers row by row: the same kind, node and variant of the same old segment.
  std::unordered_map<std::uint64_t, int> rows;
  rows.reserve(u(old.numConstraints()));
  for (int r = 0; r < old.numConstraints(); ++r) {
    const MsProblem::RowId id = old.rowId(r);
    rows.emplace(rowKey(id.kind, id.segment, id.node, id.variant), r);
  }
  out.lambda.assign(u(fresh.numConstraints()), 0.0);
  for (int r = 0; r < fresh.numConstraints(); ++r) {
    const MsProblem::RowId id = fresh.rowId(r);
    // The old problem may have twice the Simpson nodes (a clearance repair): the same time.
    const int node = id.node * old.simpsonIntervals() / fresh.simpsonIntervals();
    if (node * fresh.simpsonIntervals() != id.node * old.simpsonIntervals()) continue;
    const auto it = rows.find(rowKey(id.kind, oldSegment(id.segment), node, id.variant));
    if (it != rows.end()) out.lambda[u(r)] = w.lambda[u(it->second)];
  }
  return out;
}

}  // namespace planemap::runtime
