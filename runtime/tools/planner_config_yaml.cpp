#include "planner_config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include "planemap/common/one_line.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "planemap/runtime/planner.hpp"

namespace planemap::runtime {
namespace {

struct Binding {
  PlannerParameter info;
  std::function<double*(PlannerConfig&)> real;
  std::function<int*(PlannerConfig&)> integer;
  std::function<bool*(PlannerConfig&)> flag;
};

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

const std::vector<Binding>& bindings() {
  static const std::vector<Binding> table = [] {
    std::vector<Binding> b;
    const PlannerConfig d;
#define PM_REAL(key, field, lo, hi, help) \
  b.push_back(Binding{{key, "float", num(d.field), help, lo, hi}, [](PlannerConfig& c) { return &c.field; }, nullptr, nullptr})
#define PM_INT(key, field, lo, hi, help) \
  b.push_back(Binding{{key, "int", std::to_string(d.field), help, lo, hi}, nullptr, [](PlannerConfig& c) { return &c.field; }, nullptr})
#define PM_BOOL(key, field, help) \
  b.push_back(Binding{{key, "bool", d.field ? "true" : "false", help, 0, 1}, nullptr, nullptr, [](PlannerConfig& c) { return &c.field; }})
    PM_REAL("locate.above_tolerance_m", locate.above_tolerance_m, 0.0, 5.0, "a pose may float this far above its plane [m]");
    PM_REAL("locate.below_tolerance_m", locate.below_tolerance_m, 0.0, 5.0, "... or sink this far below it [m]");
    PM_REAL("robot.v_max_mps", robot.v_max_mps, 0.01, 20.0, "forward speed limit on level ground [m/s]");
    PM_REAL("robot.omega_max_radps", robot.omega_max_radps, 0.01, 20.0, "turn rate limit when turning in place [rad/s]");
    PM_REAL("robot.accel_max_mps2", robot.accel_max_mps2, 0.01, 20.0, "tangential acceleration limit [m/s^2]");
    PM_REAL("robot.rising_speed_ratio_at_30deg", robot.rising_speed_ratio_at_30deg, 0.01, 1.0, "fraction of v_max allowed straight up a 30 deg slope (linear in the inclination)");
    PM_REAL("robot.declining_speed_ratio_at_30deg", robot.declining_speed_ratio_at_30deg, 0.01, 1.0, "fraction of v_max allowed straight down a 30 deg slope");
    PM_REAL("robot.min_speed_ratio", robot.min_speed_ratio, 0.01, 1.0, "the ratios never fall below this");
    PM_REAL("robot.stair_heading_max_rad", robot.stair_heading_max_rad, 0.001, 1.5, "on stairs the heading stays this close to the ascent line [rad]");
    PM_REAL("robot.safety_distance_m", robot.safety_distance_m, 0.01, 5.0, "ESDF at the robot's centre stays above this; also the search's clearance [m]");
    PM_REAL("robot.endpoint_clearance_fraction", robot.endpoint_clearance_fraction, 0.01, 1.0, "a start or goal this fraction of d_s from an obstacle is still accepted");
    PM_REAL("optimizer.segment_length_m", optimizer.segment_length_m, 0.1, 20.0, "about this much path per polynomial segment [m]");
    PM_REAL("optimizer.max_segment_length_m", optimizer.max_segment_length_m, 0.1, 50.0, "no segment may grow longer than this [m]");
    PM_INT("optimizer.min_segments_per_plane", optimizer.min_segments_per_plane, 1, 20, "each plane's part has at least this many segments");
    PM_INT("optimizer.max_segments", optimizer.max_segments, 1, 1000000, "a route needing more segments is refused (problem_too_large) before its problem is built");
    PM_INT("optimizer.simpson_intervals", optimizer.simpson_intervals, 2, 64, "Simpson intervals per segment (even); constraints are imposed at its nodes");
    PM_INT("optimizer.dynamics_node_stride", optimizer.dynamics_node_stride, 1, 64, "speed, coupling, acceleration and stair rows at every this-th Simpson node (clearance rows at every even node)");
    PM_REAL("optimizer.repair_tolerance", optimizer.repair_tolerance, 0.0, 1.0, "a 50 Hz check finding a limit crossed by more than this fraction solves again, from that solution, with the crossed rows twice as dense (the clearance: twice the Simpson intervals; a dynamics limit: its rows at every node), up to three times");
    PM_REAL("optimizer.check_tolerance", optimizer.check_tolerance, 0.0, 0.01, "a plan is ok only if every limit holds at 50 Hz to this fraction (at most 1 %); beyond it the status is constraint_violated and the message names the limit, by how much, when and where");
    PM_REAL("optimizer.jerk_weight_yaw", optimizer.jerk_weight_yaw, 0.0, 1e6, "W for the yaw jerk [s^5/rad^2]");
    PM_REAL("optimizer.jerk_weight_arc", optimizer.jerk_weight_arc, 0.0, 1e6, "W for the arc-length jerk [s^5/m^2]");
    PM_REAL("optimizer.time_weight", optimizer.time_weight, 1e-6, 1e6, "epsilon_T, weight of the duration [1/s]");
    PM_REAL("optimizer.constraint_margin", optimizer.constraint_margin, 0.0, 0.49, "constraints are imposed this fraction inside their limits");
    PM_REAL("optimizer.clearance_margin_m", optimizer.clearance_margin_m, 0.0, 1.0, "the nodes keep d_s plus this from obstacles [m]");
    PM_REAL("optimizer.max_switch_gap_m", optimizer.max_switch_gap_m, 0.0, 0.1, "the robot switches planes only where the two lie at most this apart: anywhere on a crease, on the stretch of a seam (between pieces of a curved ramp) where they meet [m]");
    PM_REAL("optimizer.min_segment_duration_s", optimizer.min_segment_duration_s, 1e-3, 10.0, "shortest segment [s]");
    PM_REAL("optimizer.max_segment_duration_s", optimizer.max_segment_duration_s, 0.1, 1000.0, "longest segment [s]");
    PM_REAL("optimizer.nominal_speed_fraction", optimizer.nominal_speed_fraction, 0.01, 1.0, "the initial guess drives at this fraction of the limit");
    PM_REAL("optimizer.max_turn_per_segment_rad", optimizer.max_turn_per_segment_rad, 0.05, 6.3, "the initial layout gives a segment at most this much turning (and at most segment_length_m of travel): knots are spread evenly in travel plus turning [rad]");
    PM_REAL("optimizer.guess_extra_clearance_m", optimizer.guess_extra_clearance_m, 0.0, 2.0, "the initial path (the searched grid path pulled tight, corners rounded) keeps d_s + clearance_margin_m + this from obstacles where the searched path has that much room [m]");
    PM_REAL("optimizer.guess_max_radius_m", optimizer.guess_max_radius_m, 0.05, 20.0, "the initial path's corners are arcs of at most this radius [m]");
    PM_REAL("optimizer.narrow_segment_length_m", optimizer.narrow_segment_length_m, 0.05, 10.0, "where the initial path has less room than d_s + clearance_margin_m within narrow_floor_reach_m (a door barely wide enough), its segments are at most this long, and knots mark where such a stretch begins and ends [m]");
    PM_REAL("optimizer.narrow_floor_reach_m", optimizer.narrow_floor_reach_m, 0.0, 5.0, "where the initial path keeps less than d_s + clearance_margin_m within this (the short segments) or half this (the lowered clearance rows) of a point [m]");
    PM_REAL("optimizer.narrow_room_reach_m", optimizer.narrow_room_reach_m, 0.0, 2.0, "the room a point of the initial path has: the largest ESDF within this to either side of it, normal to the path (a path hugging a corner has room beside it; a door whose best cells keep d_s has none) [m]");
    PM_REAL("optimizer.guess_switch_turn_rad", optimizer.guess_switch_turn_rad, 0.01, 3.2, "where a part's initial path leaves its crossing point more than this off the heading the part before arrives with, the initial guess stops there and turns in place [rad]");
    PM_REAL("optimizer.narrow_floor_relief", optimizer.narrow_floor_relief, 0.0, 0.99, "a segment whose path has less room than d_s + clearance_margin_m asks its clearance rows only for that room (at least d_s, except next to a start or goal inside d_s), less this times check_tolerance times d_s (Ipopt's interior there)");
    PM_INT("optimizer.max_iterations", optimizer.max_iterations, 1, 100000, "Ipopt iteration limit");
    PM_REAL("optimizer.stall_objective_change", optimizer.stall_objective_change, 0.0, 1.0, "stop once the objective changes by less than this fraction ...");
    PM_INT("optimizer.stall_iterations", optimizer.stall_iterations, 1, 1000, "... for this many feasible iterates in a row");
    PM_REAL("optimizer.tolerance", optimizer.tolerance, 1e-12, 1.0, "Ipopt tol");
    PM_REAL("optimizer.constraint_tolerance", optimizer.constraint_tolerance, 1e-12, 1.0, "Ipopt constr_viol_tol (shooting residuals in m)");
    PM_INT("optimizer.lbfgs_history", optimizer.lbfgs_history, 1, 100, "limited-memory Hessian history");
    PM_INT("optimizer.esdf_curvature_stencil_cells", optimizer.esdf_curvature_stencil_cells, 0, 20, "the clearance rows' curvature in the Hessian: the ESDF's second derivative by central differences of its gradient over +- this many cells (the bilinear field kinks at every cell edge); 0: left out (the field taken as linear at each iterate); 2 plans more random-building queries but takes more iterations on some routes (docs/runtime.md)");
    PM_BOOL("optimizer.convex_hessian", optimizer.convex_hessian, "each segment's Hessian block with its negative eigenvalues flipped, so that Ipopt needs no inertia correction; false: the plain Hessian");
    PM_BOOL("optimizer.exact_hessian", optimizer.exact_hessian, "Newton steps with the analytic Hessian of the Lagrangian; false: limited-memory BFGS");
    PM_BOOL("optimizer.condensed_kkt", optimizer.condensed_kkt, "Ipopt's KKT systems condensed (slack and inequality rows eliminated) and factorised without pivoting in the trajectory's time order, MUMPS for any matrix where that fails; false: MUMPS for every system");
    PM_REAL("optimizer.kkt_pivot_tolerance", optimizer.kkt_pivot_tolerance, 0.0, 1e30, "a pivot of the condensed factorisation below this fraction of its row's largest entry fails it, and MUMPS factorises that matrix");
    PM_REAL("optimizer.warm_mu_init", optimizer.warm_mu_init, 1e-12, 1.0, "a warm-started replan (Planner::replan) starts Ipopt's barrier parameter here");
    PM_INT("optimizer.warm_stall_iterations", optimizer.warm_stall_iterations, 1, 1000, "a warm-started replan stops after this many feasible iterates in a row that change the objective by less than stall_objective_change (it starts from a converged solution)");
    PM_BOOL("optimizer.warm_monotone_barrier", optimizer.warm_monotone_barrier, "a warm-started replan holds Ipopt's barrier parameter at warm_mu_init (the monotone strategy) instead of choosing it anew at every iteration (the adaptive quality-function oracle)");
    PM_REAL("optimizer.replan_max_offset_m", optimizer.replan_max_offset_m, 0.0, 10.0, "Planner::replan shifts the previous solution to the new start only when that start lies this close to the previous trajectory, on its plane [m]; otherwise it plans afresh");
    PM_REAL("optimizer.replan_max_yaw_offset_rad", optimizer.replan_max_yaw_offset_rad, 0.0, 3.2, "... and heads this close to the trajectory's heading there [rad]");
    PM_BOOL("optimizer.print_ipopt", optimizer.print_ipopt, "print Ipopt's own log");
#undef PM_REAL
#undef PM_INT
#undef PM_BOOL
    return b;
  }();
  return table;
}

const Binding* find(const std::string& key) {
  for (const Binding& b : bindings())
    if (b.info.key == key) return &b;
  return nullptr;
}

Status setValue(const Binding& b, const std::string& value, PlannerConfig* config) {
  const std::string& key = b.info.key;
  if (b.flag) {
    if (value == "true" || value == "1") *b.flag(*config) = true;
    else if (value == "false" || value == "0") *b.flag(*config) = false;
    else return Status(StatusCode::kInvalidArgument, "config " + key + " = '" + value + "' is not true or false");
    return Status::Ok();
  }
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end == value.c_str() || *end != '\0' || !std::isfinite(v))
    return Status(StatusCode::kInvalidArgument, "config " + key + " = '" + value + "' is not a number");
  if (v < b.info.min || v > b.info.max)
    return Status(StatusCode::kInvalidArgument,
                  "config " + key + " = " + value + " is outside [" + num(b.info.min) + ", " + num(b.info.max) + "]");
  if (b.integer) {
    if (v != std::floor(v)) return Status(StatusCode::kInvalidArgument, "config " + key + " = " + value + " must be a whole number");
    *b.integer(*config) = static_cast<int>(v);
  } else {
    *b.real(*config) = v;
  }
  return Status::Ok();
}

Status applyNode(const YAML::Node& node, const std::string& prefix, PlannerConfig* config) {
  if (!node.IsMap()) return Status(StatusCode::kInvalidArgument, "config " + (prefix.empty() ? "file" : prefix) + " must be a mapping");
  for (const auto& kv : node) {
    const std::string key = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      const Status s = applyNode(kv.second, key, config);
      if (!s.ok()) return s;
      continue;
    }
    const Binding* b = find(key);
    if (!b) return Status(StatusCode::kInvalidArgument, "config has an unknown key '" + key + "'");
    if (!kv.second.IsScalar()) return Status(StatusCode::kInvalidArgument, "config " + key + " must be a single value");
    const Status s = setValue(*b, kv.second.as<std::string>(), config);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace

std::vector<PlannerParameter> plannerParameters() {
  std::vector<PlannerParameter> out;
  for (const Binding& b : bindings()) out.push_back(b.info);
  return out;
}

Status applyPlannerYaml(const std::string& yaml_text, const std::string& source, PlannerConfig* config) {
  PlannerConfig next = *config;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsNull()) {
      const Status s = applyNode(root, "", &next);
      if (!s.ok()) return Status(s.code(), oneLine(source + ": " + s.message()));
    }
  } catch (const YAML::Exception& e) {
    return Status(StatusCode::kBadFormat, oneLine(source + ": YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg));
  }
  const Status v = validatePlannerConfig(next);
  if (!v.ok()) return Status(v.code(), oneLine(source + ": " + v.message()));
  *config = next;
  return Status::Ok();
}

Status applyPlannerOverride(const std::string& assignment, PlannerConfig* config) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) return Status(StatusCode::kInvalidArgument, "--set '" + assignment + "' is not key=value");
  const Binding* b = find(assignment.substr(0, eq));
  if (!b) return Status(StatusCode::kInvalidArgument, "--set: unknown config key '" + assignment.substr(0, eq) + "'");
  PlannerConfig next = *config;
  Status s = setValue(*b, assignment.substr(eq + 1), &next);
  if (s.ok()) s = validatePlannerConfig(next);
  if (!s.ok()) return s;
  *config = next;
  return Status::Ok();
}

std::string plannerConfigToYaml(const PlannerConfig& config) {
  PlannerConfig copy = config;
  std::ostringstream out;
  std::string section;
  for (const Binding& b : bindings()) {
    const std::string& key = b.info.key;
    const std::string head = key.substr(0, key.find('.')), leaf = key.substr(key.find('.') + 1);
    if (head != section) out << head << ":\n", section = head;
    out << "  " << leaf << ": ";
    if (b.real) out << num(*b.real(copy));
    else if (b.integer) out << *b.integer(copy);
    else out << (*b.flag(copy) ? "true" : "false");
    out << "  # " << b.info.help << "\n";
  }
  return out.str();
}

std::string plannerParametersMarkdown() {
  std::ostringstream out;
  out << "| key | type | default | range | meaning |\n|---|---|---|---|---|\n";
  for (const Binding& b : bindings()) {
    out << "| `" << b.info.key << "` | " << b.info.type << " | " << b.info.default_value << " | ";
    if (b.flag) out << "true/false";
    else out << num(b.info.min) << " .. " << num(b.info.max);
    out << " | " << b.info.help << " |\n";
  }
  return out.str();
}

}  // namespace planemap::runtime
