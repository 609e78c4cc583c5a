#include "initial_guess.hpp"

#include <algorithm>
#include <cmath>

#include "planemap/common/geometry.hpp"
#include "planemap/runtime/drivable_path.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/speed_limit.hpp"

namespace planemap::runtime {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

double unwrapNear(double angle, double reference) { return reference + std::remainder(angle - reference, 2.0 * M_PI); }

/// The stop condition looked at every kGuessStopInterval steps; once it has said stop it says
/// so at every step.
struct StopTicker {
  const PlanStop& stop;
  PlanStatus stopped = PlanStatus::kOk;
  int steps = 0;
  bool tick() {
    if (stopped == PlanStatus::kOk && ++steps % kGuessStopInterval == 0) stopped = stop.check();
    return stopped != PlanStatus::kOk;
  }
  bool now() {
    if (stopped == PlanStatus::kOk) stopped = stop.check();
    return stopped != PlanStatus::kOk;
  }
};

/// A part's samples with the measure the knots are spread evenly in: travel in segment lengths
/// plus turning in max_turn_per_segment_rad, so that a segment neither travels nor turns too far.
struct Measured {
  std::vector<PathSample> samples;
  std::vector<double> measure;
  std::vector<double> room;  ///< per sample: the clearance to be had across the path there (roomAcross)
};

/// The clearance to be had across the path at p (heading h): the largest ESDF on a line `reach`
/// to either side of it, the least over lines normal to the path and turned 30 and 45 degrees
/// either way. A grid path hugging a corner at d_s has room beside it along all of them; at a
/// door whose best cells keep d_s there is none, and between two obstacles offset along the path
/// (a gap crossed at a slant) the line joining them has less than the normal one finds beside
/// the path.
double roomAcross(const PlaneGrid& grid, const Vec2& p, double h, double reach) {
  const int steps = std::max(1, static_cast<int>(std::ceil(reach / (0.1 * grid.resolution_m))));
  const double at_p = esdfBilinear(grid, p);
  double least = 1e300;
  for (double turn : {0.0, -0.5236, 0.5236, -0.7854, 0.7854}) {
    const Vec2 n(-std::sin(h + turn), std::cos(h + turn));
    double best = at_p;
    for (int i = 1; i <= steps; ++i)
      for (double side : {-1.0, 1.0}) best = std::max(best, esdfBilinear(grid, p + side * (reach * i / steps) * n));
    least = std::min(least, best);
  }
  return least;
}

/// Travel counts in `narrow_length` instead where the path has less than `narrow_clearance`
/// of room (roomAcross, `across` to either side) within `reach` of arc length (a door or a landing
/// barely wider than the safety distance allows): shorter segments there, whose clearance rows
/// lie closer together, with knots where such a stretch begins and ends.
Measured measure(std::vector<PathSample> samples, double segment_length, double max_turn, const PlaneGrid& grid,
                 double narrow_clearance, double reach, double across, double narrow_length, StopTicker* ticker) {
  Measured m;
  m.samples = std::move(samples);
  const std::size_t n = m.samples.size();
  m.measure.assign(n, 0.0);
  m.room.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (ticker->tick()) return m;
    const double e = esdfBilinear(grid, m.samples[i].xy);
    m.room[i] = e >= narrow_clearance ? e : roomAcross(grid, m.samples[i].xy, m.samples[i].heading, across);
  }
  std::vector<bool> narrow(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (ticker->tick()) return m;
    for (std::size_t j = 0; j < n && !narrow[i]; ++j)
      narrow[i] = std::abs(m.samples[j].s - m.samples[i].s) <= reach && m.room[j] < narrow_clearance;
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (narrow[i] != narrow[i - 1]) m.samples[i].piece_start = true;
    const double len = narrow[i - 1] || narrow[i] ? std::min(segment_length, narrow_length) : segment_length;
    m.measure[i] = m.measure[i - 1] + (m.samples[i].s - m.samples[i - 1].s) / len +
                   std::abs(m.samples[i].heading - m.samples[i - 1].heading) / max_turn;
  }
  return m;
}

/// The least room (Measured::room) along the path between arc lengths s0 and s1 (the samples
/// between and the nearest outside at both ends).
double leastRoomBetween(const Measured& m, double s0, double s1) {
  double least = 1e300;
  const std::size_t n = m.samples.size();
  for (std::size_t i = 0; i < n; ++i) {
    const bool inside = m.samples[i].s >= s0 && m.samples[i].s <= s1;
    const bool before = i + 1 < n && m.samples[i].s < s0 && m.samples[i + 1].s >= s0;
    const bool after = i > 0 && m.samples[i].s > s1 && m.samples[i - 1].s <= s1;
    if (inside || before || after) least = std::min(least, m.room[i]);
  }
  return least;
}

/// Where the knots go, in measure: at the path's pieces (a straight run, an arc, a turn in
/// place each gets its own segments, so that none spans the change from one to the next), a
/// piece cut into as many segments as its measure needs; a boundary closer than `merge` to the
/// one before is dropped. At least `min_segments` (the longest split).
std::vector<double> knotMeasures(const Measured& m, int min_segments, double merge) {
  std::vector<double> at = {0.0};
  const std::size_t last = m.samples.size() - 1;
  for (std::size_t i = 1; i <= last; ++i) {
    if (!m.samples[i].piece_start && i != last) continue;
    const double from = at.back(), to = m.measure[i];
    if (to - from < merge) {
      if (i == last && at.size() > 1) at.back() = to;  // the path's end replaces the boundary before it
      else if (i == last) at.push_back(to);
      continue;
    }
    const int n = static_cast<int>(std::ceil(to - from - 1e-9));
    for (int j = 1; j <= n; ++j) at.push_back(from + (to - from) * j / n);
  }
  if (at.size() == 1) at.push_back(m.measure.back());
  while (static_cast<int>(at.size()) - 1 < min_segments) {
    std::size_t widest = 1;
    for (std::size_t j = 1; j < at.size(); ++j)
      if (at[j] - at[j - 1] > at[widest] - at[widest - 1]) widest = j;
    at.insert(at.begin() + static_cast<long>(widest), 0.5 * (at[widest - 1] + at[widest]));
  }
  return at;
}

/// The point at measure t: position, arc length and heading interpolated between the samples
/// around it; `turning` when those two lie at one place (a turn in place); the curvature the
/// robot drives there (the heading change per length over the step, at least the arc's).
struct At {
  PathSample p;
  bool turning = false;
  double curvature = 0.0;
};

At atMeasure(const Measured& m, double t) {
  At a;
  const auto& ms = m.measure;
  std::size_t i = static_cast<std::size_t>(std::upper_bound(ms.begin(), ms.end(), t) - ms.begin());
  i = std::clamp<std::size_t>(i, 1, ms.size() - 1);
  const PathSample &p0 = m.samples[i - 1], &p1 = m.samples[i];
  const double span = ms[i] - ms[i - 1], f = span > 0 ? std::clamp((t - ms[i - 1]) / span, 0.0, 1.0) : 0.0;
  a.p = p0;
  a.p.xy = p0.xy + f * (p1.xy - p0.xy);
  a.p.s = p0.s + f * (p1.s - p0.s);
  a.p.heading = p0.heading + f * (p1.heading - p0.heading);
  const double ds = p1.s - p0.s;
  a.turning = ds < 1e-9 && std::abs(p1.heading - p0.heading) > 1e-9;
  a.curvature = ds > 1e-9 ? std::max(std::abs(p0.curvature), std::abs(p1.heading - p0.heading) / ds) : 0.0;
  a.p.curvature = ds > 1e-9 ? (p1.heading - p0.heading) / ds : 0.0;
  return a;
}

/// A point `length` before (sign −1) or after (+1) `p` along the world direction `dir`, in plane
/// pl's frame, shortened while it lies closer than `clearance` to an obstacle; false if even a
/// tenth of a metre does.
bool runPoint(const Plane& pl, const Vec2& p, const Vec3& dir, double sign, double length, double clearance, Vec2* out) {
  const Vec2 d = (pl.world_from_plane.linear().transpose() * dir).head<2>();
  if (d.norm() < 1e-9) return false;
  for (double l = length; l >= 0.1; l *= 0.5) {
    *out = p + sign * l * d.normalized();
    if (esdfBilinear(pl.grid, *out) >= clearance) return true;
  }
  return false;
}

/// Stairs straight along their ascent line: the flight's part becomes the line from its entry
/// point, its exit crossing point moved onto that line (within where the planes meet), and the
/// parts before and after get a fixed point a short run off the flight's ends.
void alignStairs(const Map& map, const PlannerConfig& config, GuessInput* in, std::vector<std::vector<bool>>* fixed) {
  const std::size_t parts = in->planes.size();
  fixed->assign(parts, {});
  auto planeOf = [&](std::size_t p) -> const Plane& { return map.planes[u(in->planes[p])]; };
  auto inFrame = [](const Plane& pl, const Vec3& w) { return Vec2((pl.world_from_plane.inverse() * w).head<2>()); };
  const double run = 0.6, clearance = config.robot.safety_distance_m + config.optimizer.clearance_margin_m;
  for (std::size_t p = 0; p < parts; ++p) {
    const Plane& st = planeOf(p);
    if (st.kind != PlaneKind::kStair) continue;
    Vec2List& line = in->polylines[p];
    const Vec2 entry = line.front();
    if (p + 1 < parts) {
      const Connection& c = map.connections[u(in->connections[p])];
      const Vec2 l0 = inFrame(st, c.endpoint0), l1 = inFrame(st, c.endpoint1);
      if (std::abs(l1.y() - l0.y()) > 1e-6) {
        double lo = 0.0, hi = 1.0;
        switchGate(st.world_from_plane, planeOf(p + 1).world_from_plane, c.endpoint0, c.endpoint1,
                   config.optimizer.max_switch_gap_m, &lo, &hi);
        in->eta[p] = std::clamp((entry.y() - l0.y()) / (l1.y() - l0.y()), lo, hi);
        const Vec3 w = c.endpoint0 + in->eta[p] * (c.endpoint1 - c.endpoint0);
        line.back() = inFrame(st, w);
        in->polylines[p + 1].front() = inFrame(planeOf(p + 1), w);
      }
    }
    line = {entry, line.back()};
    // The direction of travel on the flight, in the world, for the runs before and after it.
    const double sign = line.back().x() >= entry.x() ? 1.0 : -1.0;
    const Vec3 travel = st.world_from_plane.linear() * Vec3(sign, 0.0, 0.0);
    Vec2 q;
    if (p > 0 && planeOf(p - 1).kind != PlaneKind::kStair && in->polylines[p - 1].size() >= 2 &&
        runPoint(planeOf(p - 1), in->polylines[p - 1].back(), travel, -1.0, run, clearance, &q)) {
      Vec2List& prev = in->polylines[p - 1];
      prev.insert(prev.end() - 1, q);
      (*fixed)[p - 1].assign(prev.size(), false);
      (*fixed)[p - 1][prev.size() - 2] = true;
    }
    if (p + 1 < parts && planeOf(p + 1).kind != PlaneKind::kStair && in->polylines[p + 1].size() >= 2 &&
        runPoint(planeOf(p + 1), in->polylines[p + 1].front(), travel, 1.0, run, clearance, &q)) {
      Vec2List& next = in->polylines[p + 1];
      next.insert(next.begin() + 1, q);
      (*fixed)[p + 1].assign(next.size(), false);
      (*fixed)[p + 1][1] = true;
    }
  }
}

}  // namespace

InitialGuess makeInitialGuess(const Map& map, const GuessInput& input, const PlannerConfig& config,
                              const PlanStop& stop) {
  const OptimizerConfig& oc = config.optimizer;
  StopTicker ticker{stop};
  InitialGuess g;
  auto stopped = [&]() {
    g.stopped = ticker.stopped;
    return g;
  };
  const RobotLimits& rl = config.robot;
  GuessInput in = input;
  std::vector<std::vector<bool>> fixed;
  alignStairs(map, config, &in, &fixed);
  const std::size_t parts = in.planes.size();
  g.eta = in.eta;
  DrivablePathConfig dc;
  dc.clearance_m = rl.safety_distance_m + oc.clearance_margin_m + oc.guess_extra_clearance_m;
  dc.max_radius_m = oc.guess_max_radius_m;
  const bool turn_at_start = std::abs(in.start_v) < 0.1;
  double theta = in.start_theta;  // θ of the last knot placed
  double s_total = 0.0;
  double segments_so_far = 0.0;
  for (std::size_t p = 0; p < parts; ++p) {
    if (ticker.now()) return stopped();
    const Plane& pl = map.planes[u(in.planes[p])];
    const double yaw_offset = planeYawOffset(pl.world_from_plane);
    std::vector<PathSample> path = drivablePath(pl.grid, in.polylines[p], dc, fixed[p]);
    if (ticker.now()) return stopped();
    // Headings as θ (world-yaw-like), continuous from the knot before.
    const double shift = unwrapNear(path.front().heading + yaw_offset, theta) - (path.front().heading + yaw_offset);
    for (PathSample& ps : path) ps.heading += shift + yaw_offset;
    if (path.size() == 1) path.front().heading = theta;
    // A part whose path leaves its crossing point heading far from where the part before
    // arrived (a corner at the switch, which no arc rounds): the robot stops on the line and
    // turns in place there, as at the start; driving through it instead put the guess's
    // integrated first segment a metre off its knots, into a wall (random building 8).
    const bool turn_at_switch = p > 0 && std::abs(path.front().heading - theta) > oc.guess_switch_turn_rad;
    if (turn_at_switch) {
      PathSample first = path.front();
      first.heading = theta;
      first.piece_start = true;
      path.front().piece_start = true;
      path.insert(path.begin(), first);
    }
    if (p == 0 && turn_at_start) {  // turn in place from the start heading onto the path
      PathSample first = path.front();
      first.heading = in.start_theta;
      first.piece_start = true;
      path.front().piece_start = true;
      path.insert(path.begin(), first);
    } else if (p == 0) {
      path.front().heading = in.start_theta;
    }
    if (p + 1 == parts) {  // and onto the goal heading at the end
      const Plane& last = map.planes[u(in.planes.back())];
      g.goal_theta = unwrapNear(headingInPlane(last.world_from_plane, in.goal_yaw) + yaw_offset, path.back().heading);
      PathSample end = path.back();
      end.heading = g.goal_theta;
      end.piece_start = true;
      path.push_back(end);
    }
    // The plane's speed: the slope limit straight up or down, whichever is lower; slower where
    // the path turns, so that |ω|/ω_M + v/V stays at the same fraction of the limit. Segments
    // short enough to be driven at the limit within 80 % of the longest duration. Over the
    // 55-query set (docs/runtime.md) this, max_turn_per_segment_rad 2 and boundaries merged
    // within half a segment took the iterations from 1641 to 1245 and the segments from 2561 to
    // 1967 (0.5 m per segment on stairs, 0.3 merge and 1 rad before).
    const double ratio = std::min(slopeRatio(rl.rising_speed_ratio_at_30deg, rl.min_speed_ratio, pl.inclination_rad),
                                  slopeRatio(rl.declining_speed_ratio_at_30deg, rl.min_speed_ratio, pl.inclination_rad));
    const double V = rl.v_max_mps * std::sqrt(ratio);
    if (p > 0) g.knots.back().v = turn_at_switch ? 0.0 : std::min(g.knots.back().v, oc.nominal_speed_fraction * V);  // the switch obeys both planes
    const double seg_len = std::min(oc.segment_length_m, 0.8 * oc.max_segment_duration_s * V);
    const double target = rl.safety_distance_m + oc.clearance_margin_m;
    const Measured m = measure(std::move(path), seg_len, oc.max_turn_per_segment_rad, pl.grid, target,
                               oc.narrow_floor_reach_m, oc.narrow_room_reach_m, oc.narrow_segment_length_m, &ticker);
    if (ticker.stopped != PlanStatus::kOk) return stopped();
    // Bound the problem before sizing anything from the measure (whose segment count would
    // overflow an int on a path of 1e12 m): at least one segment per unit of measure.
    segments_so_far += std::max(0.0, m.measure.back()) + static_cast<double>(oc.min_segments_per_plane);
    if (!(segments_so_far <= static_cast<double>(oc.max_segments))) {
      g.too_many_segments = std::isfinite(segments_so_far) ? segments_so_far : 1e300;
      return g;
    }
    const std::vector<double> at = knotMeasures(m, oc.min_segments_per_plane, 0.5);
    const int n = static_cast<int>(at.size()) - 1;
    g.segments_per_part.push_back(n);
    // Each segment's clearance rows ask for d_s + clearance_margin_m, or, where the path has
    // less room within half of narrow_floor_reach_m of the segment, for what it has (less a fraction of
    // the check's tolerance, so that Ipopt has an interior there): a door whose best cells keep
    // exactly d_s leaves no point d_s + margin from both jambs.
    for (int j = 1; j <= n; ++j) {
      if (ticker.tick()) return stopped();
      const double s0 = atMeasure(m, at[u(j - 1)]).p.s, s1 = atMeasure(m, at[u(j)]).p.s;
      const double reach = 0.5 * oc.narrow_floor_reach_m;  // within the short segments' stretch
      const double least = leastRoomBetween(m, s0 - reach, s1 + reach);
      // Never below d_s away from the start and the goal (a path that passes closer, a flight's
      // axis near its side, is the guess's fault, not the map's), or below where they are.
      double lowest = rl.safety_distance_m;
      if (p == 0 && j == 1) lowest = std::min(lowest, esdfBilinear(pl.grid, m.samples.front().xy));
      if (p + 1 == parts && j == n) lowest = std::min(lowest, esdfBilinear(pl.grid, m.samples.back().xy));
      const bool narrow = least < target;
      g.clearance_floor_m.push_back(
          narrow ? std::max(least, lowest) - oc.narrow_floor_relief * oc.check_tolerance * rl.safety_distance_m : target);
      g.max_length_m.push_back(narrow ? std::max(oc.narrow_segment_length_m, 1.05 * (s1 - s0)) : oc.max_segment_length_m);
    }
    for (int j = p == 0 ? 0 : 1; j <= n; ++j) {
      const At a = atMeasure(m, at[u(j)]);
      GuessKnot k;
      k.xy = a.p.xy;
      k.theta = a.p.heading;
      k.s = s_total + a.p.s;
      k.v = a.turning ? 0.0 : oc.nominal_speed_fraction / (a.curvature / rl.omega_max_radps + 1.0 / V);
      g.knots.push_back(k);
      theta = k.theta;
    }
    s_total += m.samples.back().s;
  }
  g.knots.front().theta = in.start_theta;
  g.knots.front().v = in.start_v;
  g.knots.back().theta = g.goal_theta;
  g.knots.back().v = 0.0;
  // Durations from the distance and the knots' speeds, long enough for the turning; yaw rates
  // from the neighbours.
  const std::size_t M = g.knots.size() - 1;
  g.durations.resize(M);
  const double t_min = 2.0 * oc.min_segment_duration_s, t_max = 0.9 * oc.max_segment_duration_s;
  for (std::size_t k = 0; k < M; ++k) {
    const GuessKnot &a = g.knots[k], &b = g.knots[k + 1];
    const double ds = std::abs(b.s - a.s), dth = std::abs(b.theta - a.theta);
    const double v_sum = a.v + b.v;
    const double v_fallback = oc.nominal_speed_fraction * rl.v_max_mps;
    double t = ds < 1e-9 ? 0.0 : (v_sum > 1e-3 ? 2.0 * ds / v_sum : 3.0 * ds / v_fallback);
    t = std::max(t, dth / (0.5 * rl.omega_max_radps));
    t = std::max(t, std::abs(b.v - a.v) / (0.5 * rl.accel_max_mps2));
    g.durations[k] = std::clamp(t, t_min, t_max);
  }
  for (std::size_t k = 1; k < M; ++k)
    g.knots[k].omega = (g.knots[k + 1].theta - g.knots[k - 1].theta) / (g.durations[k - 1] + g.durations[k]);
  g.knots.front().omega = in.start_omega;
  g.knots.back().omega = 0.0;
  return g;
}

std::vector<double> initialPoint(const MsProblem& problem, const InitialGuess& g) {
  std::vector<double> x0(static_cast<std::size_t>(problem.numVariables()), 0.0);
  for (int k = 0; k < problem.numSegments(); ++k) x0[u(problem.durationVar(k))] = g.durations[u(k)];
  for (int k = 0; k < problem.numKnots(); ++k) {
    const GuessKnot& kn = g.knots[u(k)];
    x0[u(problem.knotVar(k, 0))] = kn.theta;
    x0[u(problem.knotVar(k, 1))] = kn.omega;
    x0[u(problem.knotVar(k, 3))] = kn.s;
    x0[u(problem.knotVar(k, 4))] = kn.v;
    if (problem.positionVar(k) >= 0) {
      x0[u(problem.positionVar(k))] = kn.xy.x();
      x0[u(problem.positionVar(k)) + 1] = kn.xy.y();
    }
  }
  for (std::size_t sw = 0; sw < g.eta.size(); ++sw) {  // kept where the planes meet
    double lo = 0.0, hi = 1.0;
    problem.etaRange(static_cast<int>(sw), &lo, &hi);
    x0[u(problem.etaVar(static_cast<int>(sw)))] = std::clamp(g.eta[sw], lo, hi);
  }
  return x0;
}

}  // namespace planemap::runtime
