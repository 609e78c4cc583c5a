// The YAML adapter of the compiler's configuration. A single table binds every dotted key to
// its field, range and help text; loading, overrides, validation, serialisation and the
// parameters page (docs/parameters.md, checked by a test) all read that table.
#include "planemap/compiler/config_yaml.hpp"

#include "planemap/compiler/stages.hpp"

#include <yaml-cpp/yaml.h>

#include "planemap/common/one_line.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>

namespace planemap::compiler {
namespace {

struct Binding {
  ParameterInfo info;
  std::function<double*(CompilerConfig&)> real;
  std::function<int*(CompilerConfig&)> integer;
  std::function<std::string*(CompilerConfig&)> text;
};

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::vector<Binding> bindings() {
  std::vector<Binding> b;
  const CompilerConfig d;
  auto real = [&](const std::string& key, double def, double lo, double hi, std::function<double*(CompilerConfig&)> f,
                  const std::string& help) {
    b.push_back(Binding{{key, "float", num(def), lo, hi, help}, std::move(f), nullptr, nullptr});
  };
  auto integer = [&](const std::string& key, int def, int lo, int hi, std::function<int*(CompilerConfig&)> f,
                     const std::string& help) {
    b.push_back(Binding{{key, "int", std::to_string(def), double(lo), double(hi), help}, nullptr, std::move(f), nullptr});
  };
#define PM_REAL(key, field, lo, hi, help) \
  real(key, d.field, lo, hi, [](CompilerConfig& c) { return &c.field; }, help)
#define PM_INT(key, field, lo, hi, help) integer(key, d.field, lo, hi, [](CompilerConfig& c) { return &c.field; }, help)
  b.push_back(Binding{{"frame_id", "string", d.frame_id, 0, 0, "name of the world frame written into the map"},
                      nullptr, nullptr, [](CompilerConfig& c) { return &c.frame_id; }});
  PM_REAL("robot.height_m", robot.height_m, 0.05, 5.0, "obstacles lower than this above a plane block it [m]");
  PM_REAL("robot.safety_distance_m", robot.safety_distance_m, 0.0, 3.0, "distance graph vertices and edge paths keep from obstacles [m]");
  PM_REAL("robot.max_slope_deg", robot.max_slope_deg, 0.0, 90.0, "the steepest ramp or stair the robot climbs: a steeper one stays a plane of the map, but the graph does not join it [deg]");
  PM_REAL("preanalyse.voxel_size_m", preanalyse.voxel_size_m, 0.005, 1.0, "voxel-grid downsampling leaf size [m]");
  PM_INT("preanalyse.outlier_neighbours", preanalyse.outlier_neighbours, 0, 200, "statistical outlier removal neighbours (0 turns it off)");
  PM_REAL("preanalyse.outlier_stddev", preanalyse.outlier_stddev, 0.1, 100.0, "points beyond mean + this * stddev of neighbour distance are dropped");
  PM_INT("preanalyse.normal_neighbours", preanalyse.normal_neighbours, 3, 200, "neighbours for normal estimation");
  PM_INT("preanalyse.graph_neighbours", preanalyse.graph_neighbours, 3, 200, "k nearest neighbours kept per point, shared by normal estimation and region growing");
  b.push_back(Binding{{"gravity.up", "string", d.gravity.up, 0, 0,
                       "up in the cloud's frame: 'auto' estimates it from the level surfaces (floors, ceilings, treads); or 'x,y,z' "
                       "(planemapc build --up)"},
                      nullptr, nullptr, [](CompilerConfig& c) { return &c.gravity.up; }});
  PM_REAL("gravity.search_deg", gravity.search_deg, 1.0, 45.0, "up is looked for among the normals within this of the cloud's z [deg]");
  PM_REAL("gravity.refine_deg", gravity.refine_deg, 0.05, 20.0, "... and the direction the most of their points share within this is up [deg]");
  PM_INT("gravity.min_segment_points", gravity.min_segment_points, 3, 100000000, "segments with fewer points do not vote for up");
  PM_REAL("gravity.min_tilt_deg", gravity.min_tilt_deg, 0.0, 5.0, "an estimated tilt smaller than this is noise: the cloud's z is kept [deg]");
  PM_REAL("gravity.recentre_beyond_m", gravity.recentre_beyond_m, 0.0, 1e9, "a cloud centred farther than this from the origin is compiled near it, for float precision [m]");
  PM_REAL("segment.smoothness_deg", segment.smoothness_deg, 0.1, 45.0, "region growing: largest normal angle between neighbours [deg]");
  PM_REAL("segment.curvature_threshold", segment.curvature_threshold, 0.0, 1.0, "points above this curvature do not seed growth");
  PM_INT("segment.neighbours", segment.neighbours, 3, 200, "region growing: neighbours per point");
  PM_INT("segment.min_cluster_points", segment.min_cluster_points, 1, 1000000, "smaller clusters are clutter");
  PM_REAL("segment.residual_m", segment.residual_m, 0.001, 1.0, "neighbours farther than this off the seed's tangent plane do not grow the region [m]");
  PM_REAL("segment.layer_gap_m", segment.layer_gap_m, 0.005, 2.0, "regions are split where their points leave a gap this wide along the normal [m]");
  PM_REAL("classify.max_traversable_deg", classify.max_traversable_deg, 0.0, 60.0, "planes inclined up to this are traversable [deg]");
  PM_REAL("classify.min_vertical_deg", classify.min_vertical_deg, 30.0, 90.0, "planes inclined at least this are vertical obstacles [deg]");
  PM_REAL("classify.max_plane_rms_m", classify.max_plane_rms_m, 0.001, 1.0, "segments fitting their plane worse than this are clutter [m]");
  PM_REAL("classify.min_plane_area_m2", classify.min_plane_area_m2, 0.0, 1000.0, "traversable planes smaller than this are clutter [m^2]");
  PM_REAL("classify.min_landing_area_m2", classify.min_landing_area_m2, 0.0, 1000.0, "... but a level plane at the top or bottom of a stair flight (a landing, which joins it to the next) is kept from this [m^2]");
  PM_REAL("classify.min_plane_width_m", classify.min_plane_width_m, 0.0, 100.0, "traversable planes narrower than this are clutter (wall tops) [m]");
  PM_REAL("classify.floor_max_deg", classify.floor_max_deg, 0.0, 30.0, "traversable planes flatter than this are floors, steeper ones ramps [deg]");
  PM_REAL("terraces.max_quantum_m", terraces.max_quantum_m, 0.0, 2.0, "a cloud whose heights lie on a lattice with steps up to this is a voxel map, its ramps stored as terraces one step high (0 turns the stage off) [m]");
  PM_REAL("terraces.min_quantum_m", terraces.min_quantum_m, 0.001, 2.0, "... with steps of at least this (an 8-bit height image's finer steps are not terraces) [m]");
  PM_REAL("terraces.min_quantised_fraction", terraces.min_quantised_fraction, 0.5, 1.0, "the heights are quantised when this fraction of the points lie on the lattice");
  PM_REAL("terraces.normal_deg", terraces.normal_deg, 0.0, 80.0, "terrace points have normals this close to vertical [deg]");
  PM_REAL("terraces.min_step_length_m", terraces.min_step_length_m, 0.0, 100.0, "consecutive terraces of a ramp share a step edge at least this long [m]");
  PM_REAL("terraces.min_tread_cells", terraces.min_tread_cells, 1.0, 100.0, "a ramp rises at most one step per this many lattice cells (steeper chains are left to the stair stage)");
  PM_REAL("terraces.min_helix_tread_cells", terraces.min_helix_tread_cells, 0.0, 100.0, "... a helical ramp (a chain of terraces that turns) at most one per this many (0 turns helices off)");
  PM_REAL("terraces.min_helix_turn_deg", terraces.min_helix_turn_deg, 0.0, 3600.0, "a chain of terraces whose heading turns this far in all is a helix, not a straight flight [deg]");
  PM_REAL("terraces.helix_keep_fraction", terraces.helix_keep_fraction, 0.5, 1.0, "a helical ramp's piece may leave out the fringe of its terraces that one plane does not follow (a tight helix's steep inner edge), keeping at least this fraction of their points (1: keep all)");
  PM_REAL("terraces.max_tread_depth_m", terraces.max_tread_depth_m, 0.0, 1000.0, "a terrace deeper than this (its smaller horizontal extent) is a floor or a landing where a ramp starts or ends, not one of its steps [m]");
  PM_REAL("terraces.centre_tolerance", terraces.centre_tolerance, 0.0, 1.0, "a ramp piece's terraces lie within this fraction of a step of its plane, on average");
  PM_REAL("terraces.surface_tolerance", terraces.surface_tolerance, 0.0, 2.0, "... and each of its points within half a step (the staircase) plus this fraction of a step (a curved ramp's twist)");
  PM_REAL("stairs.max_tread_depth_m", stairs.max_tread_depth_m, 0.05, 3.0, "treads are level segments at most this deep (on sparse clouds at least 5 point spacings: a voxelised ramp's steps are several voxels deep) [m]");
  PM_REAL("stairs.min_riser_m", stairs.min_riser_m, 0.0, 1.0, "adjacent treads differ in height by at least this [m]");
  PM_REAL("stairs.max_riser_m", stairs.max_riser_m, 0.01, 1.0, "... and by at most this [m]");
  PM_REAL("stairs.max_tread_gap_m", stairs.max_tread_gap_m, 0.01, 2.0, "adjacent treads are at most this far apart horizontally [m]");
  PM_REAL("stairs.tread_normal_deg", stairs.tread_normal_deg, 0.0, 45.0, "unsegmented points with normals this close to vertical may be tread points [deg]");
  PM_REAL("stairs.tread_height_tol_m", stairs.tread_height_tol_m, 0.005, 0.5, "points of one tread lie within this of their neighbours' height [m]");
  PM_INT("stairs.min_treads", stairs.min_treads, 2, 1000, "a stair flight has at least this many treads");
  PM_INT("stairs.min_median_tread_points", stairs.min_median_tread_points, 1, 100000, "a flight chained from level patches of the unsegmented points has a median step (its patches at one height) of at least this many points (noise on a slab and its underside forms patches of about a dozen, a riser apart) ...");
  PM_REAL("stairs.min_step_area_m2", stairs.min_step_area_m2, 0.0, 10.0, "... or, where the cloud is too sparse for that, of as many points as this area holds at the density its median point spacing implies (a 0.8 m wide flight's 0.22 m tread, partly seen) [m^2]");
  PM_REAL("stairs.min_flight_area_m2", stairs.min_flight_area_m2, 0.0, 1000.0, "a stair flight covers at least this much [m^2]");
  PM_REAL("stairs.min_fill_ratio", stairs.min_fill_ratio, 0.0, 1.0, "... and fills this fraction of its bounding rectangle");
  PM_REAL("layers.cell_spacings", layers.cell_spacings, 1.0, 100.0, "level layers (floors whose normals a sparse scan blurred with their slab's underside, found again in the clutter by height): columns this many median point spacings wide ...");
  PM_REAL("layers.min_cell_m", layers.min_cell_m, 0.01, 10.0, "... and at least this wide [m]");
  PM_REAL("layers.height_tol_m", layers.height_tol_m, 0.001, 1.0, "points of a column this close in height form a layer; layers of neighbouring columns this close join [m]");
  PM_INT("layers.min_points", layers.min_points, 3, 1000000, "a layer of at least this many points (and classify's area and width) becomes a floor plane");
  PM_REAL("merge.coplanar_angle_deg", merge.coplanar_angle_deg, 0.0, 45.0, "coplanar planes: normals within this [deg]");
  PM_REAL("merge.coplanar_offset_m", merge.coplanar_offset_m, 0.0, 1.0, "coplanar planes: offsets within this [m]");
  PM_REAL("merge.adjacency_m", merge.adjacency_m, 0.01, 5.0, "coplanar planes whose points come this close are merged [m]");
  PM_REAL("merge.floor_gap_spacings", merge.floor_gap_spacings, 0.0, 1000.0, "coplanar floors are also merged across a gap of up to this many median point spacings: on a sparse scan a storey's rooms come out as pieces a wall and two unsegmented margins apart");
  PM_REAL("merge.max_slab_thickness_m", merge.max_slab_thickness_m, 0.0, 5.0, "a plane with a parallel plane at most this far above ... [m]");
  PM_REAL("merge.thickness_cover", merge.thickness_cover, 0.0, 1.0, "... covering this fraction of it is a slab's underside and dropped");
  PM_REAL("ceilings.contact_min_m", ceilings.contact_min_m, 0.0, 1.0, "obstacle points at least this far off a level plane ... [m]");
  PM_REAL("ceilings.contact_max_m", ceilings.contact_max_m, 0.0, 2.0, "... and at most this far (under a slab's thickness) touch it: walls stand on a floor and end at a ceiling [m]");
  PM_INT("ceilings.min_contact_points", ceilings.min_contact_points, 1, 1000000, "a level plane touched from below by at least this many obstacle points ...");
  PM_REAL("ceilings.below_ratio", ceilings.below_ratio, 1.0, 1000.0, "... and this many times more than from above is a ceiling seen from below, and dropped");
  PM_REAL("creases.min_height_m", creases.min_height_m, 0.0, 1.0, "ramp creases (a ramp keeps the floor points along its line with a floor only over its own width there): a ramp point closer than this to a floor's plane, or noise_factor times the floor's RMS if more, is a crease point [m]");
  PM_REAL("creases.noise_factor", creases.noise_factor, 0.0, 100.0, "... see creases.min_height_m");
  PM_REAL("creases.band_length_m", creases.band_length_m, 0.01, 10.0, "the ramp's width at the crease is that of its points from the crease height on, this much further along its ascent [m]");
  PM_INT("creases.min_band_points", creases.min_band_points, 1, 1000000, "a crease is trimmed only where that band holds at least this many points");
  PM_REAL("creases.margin_m", creases.margin_m, 0.0, 5.0, "crease points up to this far beyond the band's width stay with the ramp [m]");
  PM_REAL("boundary.expansion_m", boundary.expansion_m, 0.0, 5.0, "convex boundary pushed outward by this [m]");
  PM_REAL("connect.min_angle_deg", connect.min_angle_deg, 0.1, 90.0, "planes closer to parallel than this do not connect [deg]");
  PM_REAL("connect.max_stair_turn_deg", connect.max_stair_turn_deg, 0.0, 180.0, "two stair planes connect directly only if their ascent directions agree within this (two pieces of one flight); flights at an angle meet through their landing [deg]");
  PM_REAL("connect.min_length_m", connect.min_length_m, 0.0, 100.0, "shorter connection lines are dropped [m]");
  PM_REAL("connect.max_point_distance_m", connect.max_point_distance_m, 0.01, 5.0, "a connection needs points of both planes this close to it [m]");
  PM_REAL("connect.stair_reach_m", connect.stair_reach_m, 0.0, 2.0, "a stair's connection line may lie this far beyond its polygon, while its points stay within connect.max_point_distance_m of it (with the boundary's expansion_m that allows 0.10 m at the defaults) (its plane runs through the middle of its risers; its top and foot lines lie at the floor's edge, where its points end up to a tread short), and its polygon is grown to take the line in [m]");
  PM_REAL("connect.seam_min_inclination_deg", connect.seam_min_inclination_deg, 0.0, 90.0, "two planes, neither a stair and one inclined at least this, that do not meet in a crease (neighbouring pieces of a curved ramp, a shallow ramp and its landing) ... [deg]");
  PM_REAL("connect.seam_height_tol_m", connect.seam_height_tol_m, 0.0, 1.0, "... join along the seam where their points meet, if their heights there differ by at most this on average [m]");
  PM_REAL("grid.resolution_m", grid.resolution_m, 0.01, 2.0, "grid cell size [m]");
  PM_INT("grid.fill_holes_cells", grid.fill_holes_cells, 0, 20, "morphological closing radius for the Safe mask, at least [cells]");
  PM_REAL("grid.sparse_occupancy", grid.sparse_occupancy, 0.0, 1.0, "a plane is sparse when fewer than this fraction of the cells next to its points hold points themselves (a scan of a few points per m^2, or a voxel map coarser than the grid) ...");
  PM_REAL("grid.fill_gain_fraction", grid.fill_gain_fraction, 0.0, 1.0, "... grown a cell at a time while each step makes more than this fraction of the plane Safe: on a sparse scan (a few points per m^2) the gaps between points are several cells wide, on a dense one the first step gains nothing (0: grow to max_fill_m)");
  PM_REAL("grid.max_fill_m", grid.max_fill_m, 0.0, 10.0, "... up to this radius [m]");
  PM_REAL("grid.overlap_depth_m", grid.overlap_depth_m, 0.0, 20.0, "Overlap is marked this far past a connection line [m]");
  PM_REAL("grid.line_fill_m", grid.line_fill_m, 0.0, 5.0, "Unknown cells on the plane's own side of a connection line, across from it and this close to it, become Safe [m]");
  PM_REAL("grid.alpha_m", grid.alpha_m, 0.01, 10.0, "alpha-shape radius for vertical planes' boundaries [m]");
  PM_REAL("grid.obstacle_floor_m", grid.obstacle_floor_m, -1.0, 1.0, "wall boundary points lower than this above a plane are ignored [m]");
  PM_INT("grid.min_clutter_points", grid.min_clutter_points, 1, 1000, "a cell is Occupied by loose clutter only with at least this many clutter points in it (a lone noise point is not an obstacle)");
  PM_REAL("grid.bump_height_m", grid.bump_height_m, -1.0, 1.0, "loose clutter points lower than this above a plane are bumps the robot drives over, not obstacles [m]");
  PM_REAL("graph.vertex_step_m", graph.vertex_step_m, 0.005, 1.0, "step when searching a feasible vertex along a line [m]");
  PM_REAL("graph.max_switch_gap_m", graph.max_switch_gap_m, 0.0, 0.1, "a vertex lies where the two planes are at most this apart: on a crease anywhere, on a seam between two pieces of a curved ramp (which part towards its ends) on the stretch where they meet; at most the planner's optimizer.max_switch_gap_m [m]");
#undef PM_REAL
#undef PM_INT
  return b;
}

Status setValue(const Binding& b, const std::string& value, CompilerConfig* config) {
  const std::string& key = b.info.key;
  if (b.text) {
    if (value.empty()) return Status(StatusCode::kInvalidArgument, "config " + key + " must not be empty");
    *b.text(*config) = value;
    return Status::Ok();
  }
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end == value.c_str() || *end != '\0' || !std::isfinite(v)) {
    return Status(StatusCode::kInvalidArgument, "config " + key + " = '" + value + "' is not a number");
  }
  if (v < b.info.min || v > b.info.max) {
    return Status(StatusCode::kInvalidArgument, "config " + key + " = " + value + " is outside [" + num(b.info.min) +
                                                    ", " + num(b.info.max) + "]");
  }
  if (b.integer) {
    if (v != std::floor(v)) return Status(StatusCode::kInvalidArgument, "config " + key + " = " + value + " must be a whole number");
    *b.integer(*config) = static_cast<int>(v);
  } else {
    *b.real(*config) = v;
  }
  return Status::Ok();
}

const Binding* find(const std::vector<Binding>& all, const std::string& key) {
  for (const Binding& b : all) {
    if (b.info.key == key) return &b;
  }
  return nullptr;
}

Status applyNode(const YAML::Node& node, const std::string& prefix, const std::vector<Binding>& all,
                 CompilerConfig* config) {
  if (!node.IsMap()) return Status(StatusCode::kInvalidArgument, "config " + (prefix.empty() ? "file" : prefix) + " must be a mapping");
  for (const auto& kv : node) {
    const std::string key = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      const Status s = applyNode(kv.second, key, all, config);
      if (!s.ok()) return s;
      continue;
    }
    const Binding* b = find(all, key);
    if (!b) return Status(StatusCode::kInvalidArgument, "config has an unknown key '" + key + "'");
    if (!kv.second.IsScalar()) return Status(StatusCode::kInvalidArgument, "config " + key + " must be a single value");
    const Status s = setValue(*b, kv.second.as<std::string>(), config);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace

std::vector<ParameterInfo> compilerParameters() {
  std::vector<ParameterInfo> out;
  for (const Binding& b : bindings()) out.push_back(b.info);
  return out;
}

Status applyConfigYaml(const std::string& yaml_text, const std::string& source, CompilerConfig* config) {
  const auto all = bindings();
  CompilerConfig next = *config;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (root.IsNull()) return Status::Ok();
    const Status s = applyNode(root, "", all, &next);
    if (!s.ok()) return Status(s.code(), oneLine(source + ": " + s.message()));
  } catch (const YAML::Exception& e) {
    return Status(StatusCode::kBadFormat, oneLine(source + ": YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg));
  }
  const Status v = validateConfig(next);
  if (!v.ok()) return Status(v.code(), oneLine(source + ": " + v.message()));
  *config = next;
  return Status::Ok();
}

Status applyConfigOverride(const std::string& assignment, CompilerConfig* config) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    return Status(StatusCode::kInvalidArgument, "--set '" + assignment + "' is not key=value");
  }
  const std::string key = assignment.substr(0, eq);
  const auto all = bindings();
  const Binding* b = find(all, key);
  if (!b) return Status(StatusCode::kInvalidArgument, "--set: unknown config key '" + key + "'");
  CompilerConfig next = *config;
  Status s = setValue(*b, assignment.substr(eq + 1), &next);
  if (!s.ok()) return s;
  s = validateConfig(next);
  if (!s.ok()) return s;
  *config = next;
  return Status::Ok();
}

Status validateConfig(const CompilerConfig& config) {
  CompilerConfig copy = config;
  for (const Binding& b : bindings()) {
    if (b.text) continue;
    const double v = b.real ? *b.real(copy) : *b.integer(copy);
    if (!std::isfinite(v) || v < b.info.min || v > b.info.max) {
      return Status(StatusCode::kInvalidArgument, "config " + b.info.key + " = " + num(v) + " is outside [" +
                                                      num(b.info.min) + ", " + num(b.info.max) + "]");
    }
  }
  if (config.stairs.min_riser_m >= config.stairs.max_riser_m) {
    return Status(StatusCode::kInvalidArgument, "config stairs.min_riser_m must be below stairs.max_riser_m");
  }
  if (config.terraces.max_quantum_m > 0.0 && config.terraces.min_quantum_m > config.terraces.max_quantum_m) {
    return Status(StatusCode::kInvalidArgument, "config terraces.min_quantum_m must not exceed terraces.max_quantum_m");
  }
  if (config.preanalyse.normal_neighbours > config.preanalyse.graph_neighbours) {
    return Status(StatusCode::kInvalidArgument, "config preanalyse.normal_neighbours must not exceed preanalyse.graph_neighbours");
  }
  {
    const Status g = checkGravityConfig(config.gravity);
    if (!g.ok()) return g;
  }
  if (config.ceilings.contact_min_m >= config.ceilings.contact_max_m) {
    return Status(StatusCode::kInvalidArgument, "config ceilings.contact_min_m must be below ceilings.contact_max_m");
  }
  if (config.classify.max_traversable_deg >= config.classify.min_vertical_deg) {
    return Status(StatusCode::kInvalidArgument, "config classify.max_traversable_deg must be below classify.min_vertical_deg");
  }
  return Status::Ok();
}

std::string configToYaml(const CompilerConfig& config) {
  CompilerConfig copy = config;
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> groups;
  std::vector<std::string> order;
  std::ostringstream out;
  for (const Binding& b : bindings()) {
    const auto dot = b.info.key.find('.');
    const std::string value = b.text ? *b.text(copy) : b.real ? num(*b.real(copy)) : std::to_string(*b.integer(copy));
    if (dot == std::string::npos) {
      out << b.info.key << ": " << value << "\n";
      continue;
    }
    const std::string group = b.info.key.substr(0, dot);
    if (!groups.count(group)) order.push_back(group);
    groups[group].emplace_back(b.info.key.substr(dot + 1), value);
  }
  for (const std::string& g : order) {
    out << g << ":\n";
    for (const auto& [k, v] : groups[g]) out << "  " << k << ": " << v << "\n";
  }
  return out.str();
}

}  // namespace planemap::compiler
