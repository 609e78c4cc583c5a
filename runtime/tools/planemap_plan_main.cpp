// planemap-plan: load a map, plan from a start pose to a goal pose, print the outcome and
// optionally write the sampled trajectory. Thin: parse flags, build a query, call the planner.
// Exit 0: planned; 1: bad arguments, config or map; 2: the planner returned a failure status.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planemap/common/map_io.hpp"
#include "planemap/common/parameter_hint.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/locate.hpp"
#include "planemap/runtime/planner.hpp"
#include "planemap/runtime/speed_limit.hpp"
#include "planemap/common/version_text.hpp"
#include "planner_config_yaml.hpp"
#include "planemap/common/file_write.hpp"
#include "planemap/common/guarded_main.hpp"

namespace rt = planemap::runtime;
using planemap::Status;

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "planemap-plan: error: %s\n", message.c_str());
  return 1;
}

/// "x,y,z,yaw" -> pose; false with a message on anything else.
bool parsePose(const std::string& text, const std::string& what, rt::Pose* pose, std::string* error) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0') {
      *error = "--" + what + " '" + text + "': '" + item + "' is not a number";
      return false;
    }
    v.push_back(d);
  }
  if (v.size() != 4) {
    *error = "--" + what + " '" + text + "' must be x,y,z,yaw (metres, radians)";
    return false;
  }
  pose->position = planemap::Vec3(v[0], v[1], v[2]);
  pose->yaw_rad = v[3];
  return true;
}

/// Samples at `rate_hz` as CSV or JSON, written to a temporary file and renamed. Besides the
/// state, each sample carries the limits in force there: the slope speed limit for its
/// direction of motion and the turn-rate limit the v-omega coupling leaves at its speed.
Status writeTrajectory(const rt::PlanResult& plan, const planemap::Map& map, const rt::RobotLimits& limits,
                       const std::string& path, double rate_hz) {
  const rt::Trajectory& traj = plan.trajectory;
  const bool json = path.size() >= 5 && path.substr(path.size() - 5) == ".json";
  const int n = std::max(1, static_cast<int>(std::ceil(traj.duration() * rate_hz)));
  std::ostringstream out;
  nlohmann::json samples = nlohmann::json::array();
  if (!json) out << "t,plane,x,y,z,yaw,pitch,roll,v,omega,accel,v_limit,omega_limit\n";
  out.precision(9);
  for (int i = 0; i <= n; ++i) {
    const rt::State s = traj.sample(std::min(traj.duration(), i / rate_hz));
    const planemap::Plane& pl = map.planes[static_cast<std::size_t>(s.plane)];
    const double v_limit = rt::speedLimitForMotion(limits, pl.inclination_rad, s.heading_in_plane, s.v);
    const double omega_limit = limits.omega_max_radps * std::max(0.0, 1.0 - std::abs(s.v) / v_limit);
    if (json) {
      samples.push_back({{"t", s.t}, {"plane", s.plane}, {"x", s.position.x()}, {"y", s.position.y()},
                         {"z", s.position.z()}, {"yaw", s.yaw}, {"pitch", s.pitch}, {"roll", s.roll}, {"v", s.v},
                         {"omega", s.omega}, {"accel", s.accel}, {"v_limit", v_limit}, {"omega_limit", omega_limit}});
    } else {
      out << s.t << ',' << s.plane << ',' << s.position.x() << ',' << s.position.y() << ',' << s.position.z() << ','
          << s.yaw << ',' << s.pitch << ',' << s.roll << ',' << s.v << ',' << s.omega << ',' << s.accel << ','
          << v_limit << ',' << omega_limit << '\n';
    }
    if (s.t >= traj.duration()) break;
  }
  if (json) {
    nlohmann::json search = nlohmann::json::array();
    for (const planemap::Vec3& p : plan.search.path) search.push_back({p.x(), p.y(), p.z()});
    const nlohmann::json summary = {{"status", rt::toString(plan.status)},  {"search_ms", plan.timings.search_ms},
                                    {"optimize_ms", plan.timings.optimize_ms}, {"iterations", plan.iterations},
                                    {"length_m", plan.length_m},                {"duration_s", plan.duration_s},
                                    {"worst_constraint_violation", plan.check.worstViolation()}};
    out << nlohmann::json{{"rate_hz", rate_hz}, {"duration_s", traj.duration()}, {"planes", plan.planes}, {"plan", summary},
                          {"search_path", search}, {"samples", samples}}.dump(1)
        << '\n';
  }
  return planemap::writeFileAtomically(path, out.str());
}

/// A config error with the parameter to change and a value to try.
std::string withConfigHint(const std::string& message) {
  std::vector<planemap::ParameterDefault> params;
  for (const rt::PlannerParameter& p : rt::plannerParameters()) params.push_back({p.key, p.default_value});
  return message + planemap::parameterHint(message, params, planemap::setFlag, "--print-config lists every key");
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// For a failed plan that a parameter can fix: that parameter and a value to try ("" if none).
std::string planHint(const rt::PlanResult& r, const rt::Query& q, const planemap::Map& map, const rt::PlannerConfig& c,
                     double deadline_ms) {
  switch (r.status) {
    case rt::PlanStatus::kInvalidInput:  // a start state beyond the robot's limits (the message names the limit)
      if (r.message.find("robot.v_max_mps") != std::string::npos)
        return "if the robot can go that fast try --set robot.v_max_mps=" + num(std::ceil(std::abs(q.start_v_mps) * 10) / 10);
      if (r.message.find("robot.omega_max_radps") != std::string::npos)
        return "if the robot can turn that fast try --set robot.omega_max_radps=" +
               num(std::ceil(std::abs(q.start_omega_radps) * 10) / 10);
      return "";
    case rt::PlanStatus::kTimedOut:
      return deadline_ms > 0 ? "try --deadline-ms " + num(deadline_ms * 4) : "";
    case rt::PlanStatus::kStartOutsideMap:
    case rt::PlanStatus::kGoalOutsideMap: {
      // A pose above or below a plane's area, beyond the tolerance: the tolerance that finds it.
      const rt::Pose& pose = r.status == rt::PlanStatus::kStartOutsideMap ? q.start : q.goal;
      for (double factor = 2; factor <= 16; factor *= 2) {
        rt::Location at;
        rt::LocateConfig wider = c.locate;
        wider.above_tolerance_m *= factor;
        if (rt::locate(map, pose.position, wider, &at))
          return "it floats above plane " + std::to_string(at.plane) + "; try --set locate.above_tolerance_m=" + num(wider.above_tolerance_m);
        wider = c.locate;
        wider.below_tolerance_m *= factor;
        if (rt::locate(map, pose.position, wider, &at))
          return "it lies below plane " + std::to_string(at.plane) + "; try --set locate.below_tolerance_m=" + num(wider.below_tolerance_m);
      }
      return "";
    }
    case rt::PlanStatus::kStartOccupied:
    case rt::PlanStatus::kGoalOccupied: {
      // Only a pose outside the obstacles, closer than the accepted clearance, can be let in.
      const bool start = r.status == rt::PlanStatus::kStartOccupied;
      rt::Location at;
      if (!rt::locate(map, (start ? q.start : q.goal).position, c.locate, &at)) return "";
      const double clearance = rt::esdfBilinear(map.planes[static_cast<std::size_t>(at.plane)].grid, at.plane_xy);
      const double fraction = std::floor(100.0 * clearance / c.robot.safety_distance_m) / 100.0;
      if (fraction <= 0.0) return "";
      char at_m[32];
      std::snprintf(at_m, sizeof(at_m), "%.3f", clearance);
      return std::string("the ") + (start ? "start" : "goal") + " is " + at_m +
             " m from an obstacle; to accept it try --set robot.endpoint_clearance_fraction=" + num(fraction);
    }
    case rt::PlanStatus::kProblemTooLarge:
      return "try --set optimizer.max_segments=" + std::to_string(c.optimizer.max_segments * 4) +
             " or a longer optimizer.segment_length_m=" + num(c.optimizer.segment_length_m * 2);
    case rt::PlanStatus::kOptimizationFailed:
      return "through a narrow passage try --set optimizer.clearance_margin_m=0; otherwise optimizer.max_iterations=" +
             std::to_string(c.optimizer.max_iterations * 2);
    case rt::PlanStatus::kConstraintViolated:
      return "try --set optimizer.constraint_margin=" + num(std::min(0.5, c.optimizer.constraint_margin * 2));
    default:
      return "";
  }
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app{"planemap-plan: plan a trajectory on a plane-graph map (.pmap)", "planemap-plan"};
  app.set_version_flag("--version", planemap::versionText("planemap-plan", true, false));
  std::string map_path, start_text, goal_text, config_file, output, trusted_key;
  std::vector<std::string> sets;
  double start_v = 0.0, start_omega = 0.0, rate_hz = 20.0, deadline_ms = 0.0;
  bool json = false, print_config = false, markdown = false;
  app.add_option("map", map_path, "map file (.pmap)");
  app.add_option("--start", start_text, "start pose x,y,z,yaw (world, metres and radians)");
  app.add_option("--goal", goal_text, "goal pose x,y,z,yaw");
  app.add_option("--start-v", start_v, "current forward speed, for replanning while moving [m/s]");
  app.add_option("--start-omega", start_omega, "current turn rate [rad/s]");
  app.add_option("--deadline-ms", deadline_ms, "give up (status timed_out) after this long; 0 = no deadline");
  app.add_option("--trusted-key", trusted_key,
                 "load the map only if this public key signed it (planemapc keygen's .pub; docs/signing.md)");
  app.add_option("--config", config_file, "planner config YAML (see docs/parameters-runtime.md)");
  app.add_option("--set", sets, "override one parameter: key=value (repeatable)");
  app.add_option("-o,--output", output, "write the sampled trajectory: .csv or .json");
  app.add_option("--rate", rate_hz, "sampling rate of --output [Hz], 0.001 .. 10000")
      ->check(CLI::Range(0.001, 10000.0))
      ->capture_default_str();
  app.footer("Exit status: 0 planned; 1 bad arguments, config or map; 2 the planner failed (status printed).");
  app.add_flag("--json", json, "print the outcome as one JSON object");
  app.add_flag("--print-config", print_config, "print the config (defaults, --config, --set) as YAML and exit");
  app.add_flag("--markdown", markdown, "print the parameter table of docs/parameters-runtime.md and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return fail(e.what() + std::string(" (see --help)"));  // exit 1, as the footer says
  }

  rt::PlannerConfig config;
  if (!config_file.empty()) {
    std::ifstream in(config_file);
    if (!in) return fail("cannot read config file '" + config_file + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    const Status s = rt::applyPlannerYaml(ss.str(), config_file, &config);
    if (!s.ok()) return fail(withConfigHint(s.message()));
  }
  for (const std::string& a : sets) {
    const Status s = rt::applyPlannerOverride(a, &config);
    if (!s.ok()) return fail(withConfigHint(s.message()));
  }
  if (markdown) {
    std::fputs(rt::plannerParametersMarkdown().c_str(), stdout);
    return 0;
  }
  if (print_config) {
    std::fputs(rt::plannerConfigToYaml(config).c_str(), stdout);
    return 0;
  }
  if (map_path.empty()) return fail("a map file is required (see --help)");
  if (start_text.empty() || goal_text.empty()) return fail("--start and --goal are required (x,y,z,yaw)");
  rt::Query query;
  std::string error;
  if (!parsePose(start_text, "start", &query.start, &error) || !parsePose(goal_text, "goal", &query.goal, &error))
    return fail(error);
  query.start_v_mps = start_v;
  query.start_omega_radps = start_omega;

  planemap::MapReadOptions read_options;
  if (!trusted_key.empty()) {
    planemap::PublicKey key;
    const Status k = planemap::readPublicKeyFile(trusted_key, &key);
    if (!k.ok()) return fail("--trusted-key: " + k.message());
    read_options.trusted_key = key;
  }
  planemap::Map map;
  const Status loaded = planemap::readMap(map_path, &map, read_options);
  if (!loaded.ok()) return fail(loaded.message());
  if (deadline_ms > 0.0)
    query.deadline = std::chrono::steady_clock::now() +
                     std::chrono::microseconds(static_cast<long long>(deadline_ms * 1000.0));
  const rt::Planner planner(map, config);
  const rt::PlanResult r = planner.plan(query);
  const bool ok = r.status == rt::PlanStatus::kOk;
  const std::string hint = ok ? "" : planHint(r, query, map, config, deadline_ms);
  if (json) {
    nlohmann::json j = {{"status", rt::toString(r.status)},
                        {"message", r.message},
                        {"locate_ms", r.timings.locate_ms},
                        {"search_ms", r.timings.search_ms},
                        {"optimize_ms", r.timings.optimize_ms},
                        {"optimize_cpu_ms", r.timings.optimize_cpu_ms},
                        {"iterations", r.iterations},
                        {"segments", r.segments},
                        {"length_m", r.length_m},
                        {"duration_s", r.duration_s},
                        {"planes", r.planes},
                        {"search_length_m", r.search.cost_m},
                        {"equality_error_m", r.equality_error_m},
                        {"switch_gap_m", r.switch_gap_m},
                        {"worst_constraint_violation", r.check.worstViolation()},
                        {"worst_constraint", r.check.worstName()},
                        {"kkt_condensed_factorizations", r.kkt.condensed_factorizations},
                        {"kkt_fallback_factorizations", r.kkt.fallback_factorizations},
                        {"kkt_max_relative_residual", r.kkt.max_relative_residual}};
    if (!hint.empty()) j["hint"] = hint;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("status: %s (%s)\n", rt::toString(r.status), r.message.c_str());
    if (!hint.empty()) std::printf("hint: %s\n", hint.c_str());
    std::printf("timings: locate %.3f ms, search %.3f ms, optimise %.1f ms (%.1f ms CPU)\n", r.timings.locate_ms,
                r.timings.search_ms, r.timings.optimize_ms, r.timings.optimize_cpu_ms);
    if (r.segments > 0)
      std::printf("ipopt: %d iterations, %d segments, %d variables, %d constraints; KKT systems: %d condensed, %d by MUMPS\n",
                  r.iterations, r.segments, r.variables, r.constraints, r.kkt.condensed_factorizations,
                  r.kkt.fallback_factorizations);
    if (ok) {
      std::printf("trajectory: %.2f m in %.2f s (searched path %.2f m)\n", r.length_m, r.duration_s, r.search.cost_m);
      std::string planes;
      for (int p : r.planes) planes += (planes.empty() ? "" : " -> ") + std::to_string(p);
      std::printf("planes: %s\n", planes.c_str());
      std::printf("constraints at 50 Hz: speed %.1f%%, coupling %.1f%%, acceleration %.1f%%, stair heading %.1f%%, "
                  "clearance %.1f%% of d_s (at %.2f s); plane-end error %.2g m; switch gap %.2g m\n",
                  100 * r.check.max_speed_ratio, 100 * r.check.max_coupling_ratio, 100 * r.check.max_accel_ratio,
                  100 * r.check.max_stair_ratio, 100 * r.check.min_esdf_ratio, r.check.min_esdf_time_s, r.equality_error_m,
                  r.switch_gap_m);
    }
  }
  if (!ok) return 2;
  if (!output.empty()) {
    const Status w = writeTrajectory(r, map, config.robot, output, rate_hz);
    if (!w.ok()) return fail(w.message());
    if (!json) std::printf("wrote %s\n", output.c_str());
  }
  return 0;
}

int main(int argc, char** argv) { return planemap::guardedMain(run, fail, argc, argv); }
