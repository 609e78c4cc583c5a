#include "planemap/compiler/pipeline.hpp"

#include <chrono>
#include <sstream>

#include "planemap/compiler/cloud_io.hpp"
#include "planemap/compiler/config_yaml.hpp"
#include "planemap/compiler/stages.hpp"
#include "planemap/version.hpp"

namespace planemap::compiler {
namespace {

class StageTimer {
 public:
  StageTimer(CompileReport* report, const StageCallback& cb) : report_(report), cb_(cb) {}
  void start() { t0_ = std::chrono::steady_clock::now(); }
  void finish(const std::string& name, const std::string& summary) {
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count();
    report_->stages.push_back(StageReport{name, ms, summary});
    report_->total_ms += ms;
    if (cb_) cb_(report_->stages.back());
  }

 private:
  CompileReport* report_;
  const StageCallback& cb_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

Status compileCloud(const PointCloud& cloud, const CompilerConfig& config, Map* out, CompileReport* report,
                    const StageCallback& on_stage) {
  Status s = validateConfig(config);
  if (!s.ok()) return s;
  StageTimer timer(report, on_stage);
  const std::string n = std::to_string(cloud.points.size());

  timer.start();
  AnalysedCloud analysed;
  s = preanalyse(cloud, config.preanalyse, &analysed);
  if (!s.ok()) return s;
  report->analysed_points = analysed.points.size();
  timer.finish("preanalyse", n + " -> " + std::to_string(analysed.points.size()) + " points with normals");

  timer.start();
  Segments segments;
  s = segmentRegions(analysed, config.segment, &segments);
  if (!s.ok()) return s;
  timer.finish("segment", std::to_string(segments.clusters.size()) + " regions");

  timer.start();
  LevelFrame level;
  s = levelCloud(config.gravity, segments, &analysed, &level);
  if (!s.ok()) return s;
  {
    std::ostringstream summary;
    summary.precision(3);
    summary << "up " << level.up.x() << ", " << level.up.y() << ", " << level.up.z() << " ("
            << (config.gravity.up != "auto" ? "given" : level.estimated ? "from the level surfaces" : "too few level surfaces: z")
            << "), " << level.tilt_deg << " deg from z";
    timer.finish("level", summary.str());
  }

  timer.start();
  ClassifiedPlanes planes;
  s = classifyPlanes(analysed, segments, config.classify, &planes);
  if (!s.ok()) return s;
  timer.finish("classify", std::to_string(planes.traversable.size()) + " traversable, " +
                               std::to_string(planes.vertical.size()) + " vertical, " +
                               std::to_string(planes.clutter.size()) + " clutter points");

  timer.start();
  {
    const TerraceCounts t = mergeTerraceRamps(analysed, config.terraces, config.classify, &planes);
    std::ostringstream summary;
    if (t.quantum_m > 0.0) {
      summary << "heights quantised in " << t.quantum_m << " m steps: " << t.terraces << " terraces, " << t.chains
              << " chains, " << t.pieces << " ramp pieces";
    } else {
      summary << "heights not quantised, nothing to do";
    }
    timer.finish("terraces", summary.str());
  }

  timer.start();
  report->stair_flights = mergeStairs(analysed, config.stairs, &planes);
  timer.finish("stairs", std::to_string(report->stair_flights) + " stair flights merged");

  timer.start();
  const int layers = recoverLevelLayers(analysed, config.layers, config.classify, &planes);
  timer.finish("layers", std::to_string(layers) + " level layers found among the clutter");

  timer.start();
  const int sparse_flights = recoverSparseFlights(analysed, config.stairs, &planes);
  report->stair_flights += sparse_flights;
  timer.finish("shapes", std::to_string(sparse_flights) + " stair flights found by their shape among the clutter");

  timer.start();
  const MergeCounts merged = mergePlanes(analysed, config.merge, config.classify, &planes);
  timer.finish("merge", std::to_string(merged.merged) + " merged, " + std::to_string(merged.dropped_undersides) +
                            " undersides dropped, " + std::to_string(planes.traversable.size()) + " traversable planes");
  timer.start();
  std::vector<double> ceiling_heights;
  const int ceilings_touched = dropCeilingsByContact(analysed, config.ceilings, &planes, &ceiling_heights);
  timer.finish("ceilings", std::to_string(ceilings_touched) + " ceilings (touched from below) dropped, " +
                               std::to_string(planes.traversable.size()) + " traversable planes");
  timer.start();
  const int crease_points = trimRampCreases(analysed, config.creases, config.merge.adjacency_m, &planes);
  timer.finish("creases", std::to_string(crease_points) + " points along ramp creases, past the ramps' sides, left to the floors");
  if (planes.traversable.empty()) {
    return Status(StatusCode::kEmptyInput, "no traversable surface found in the cloud (no level or inclined plane of at least " +
                                               std::to_string(config.classify.min_plane_area_m2) + " m^2)");
  }

  timer.start();
  std::vector<PlaneGeometry> geometry;
  s = computeBoundaries(analysed, planes.traversable, config.boundary, &geometry);
  if (!s.ok()) return s;
  timer.finish("boundary", std::to_string(geometry.size()) + " convex boundaries");

  timer.start();
  Map map;
  map.connections = connectPlanes(geometry, config.connect);
  reachConnectionLines(map.connections, &geometry);
  timer.finish("connect", std::to_string(map.connections.size()) + " connections");

  timer.start();
  ObstaclePoints obstacles;
  s = obstaclePoints(analysed, planes, config.grid, &obstacles);
  if (!s.ok()) return s;
  const int ceilings = dropCeilings(&geometry, &map.connections, obstacles, config.robot, ceiling_heights);
  timer.finish("obstacles", std::to_string(obstacles.size()) + " obstacle points, " + std::to_string(ceilings) +
                                " ceilings dropped, " + std::to_string(geometry.size()) + " planes left");
  if (geometry.empty()) return Status(StatusCode::kEmptyInput, "no traversable surface left after dropping ceilings");

  timer.start();
  std::vector<PlaneGrid> grids;
  s = rasterisePlanes(geometry, map.connections, obstacles, config.grid, config.robot, &grids);
  if (!s.ok()) return s;
  std::size_t cells = 0;
  for (const PlaneGrid& g : grids) cells += g.size();
  timer.finish("rasterise", std::to_string(cells) + " cells in " + std::to_string(grids.size()) + " grids");

  timer.start();
  for (std::size_t i = 0; i < geometry.size(); ++i) {
    Plane p;
    p.id = static_cast<int>(i);
    p.kind = geometry[i].kind;
    p.inclination_rad = geometry[i].inclination_rad;
    p.world_from_plane = geometry[i].world_from_plane;
    p.polygon = geometry[i].polygon;
    p.grid = std::move(grids[i]);
    computeEsdf(&p.grid);
    map.planes.push_back(std::move(p));
  }
  timer.finish("esdf", std::to_string(map.planes.size()) + " distance fields");

  timer.start();
  const GraphStats gs = buildPlaneGraph(&map, config.graph, config.robot);
  timer.finish("graph", std::to_string(map.vertices.size()) + " vertices, " + std::to_string(map.edges.size()) + " edges" +
                            (gs.connections_without_vertex ? ", " + std::to_string(gs.connections_without_vertex) +
                                                                 " connections without a feasible vertex"
                                                           : "") +
                            (gs.connections_too_steep ? ", " + std::to_string(gs.connections_too_steep) +
                                                            " connections to planes steeper than robot.max_slope_deg"
                                                      : ""));
  mapToCloudFrame(level, &map);
  map.meta.frame_id = config.frame_id;
  map.meta.compiler_version = std::string("planemapc ") + PLANEMAP_VERSION_STRING;
  map.meta.config_yaml = configToYaml(config);
  s = validateMap(map);
  if (!s.ok()) return Status(StatusCode::kInternal, "compiled map fails validation: " + s.message());
  *out = std::move(map);
  return Status::Ok();
}

Status compileFiles(const std::vector<std::string>& paths, const CompilerConfig& config, Map* map,
                    CompileReport* report, const StageCallback& on_stage) {
  const auto t0 = std::chrono::steady_clock::now();
  PointCloud cloud;
  CloudLoadStats stats;
  Status s = loadClouds(paths, &cloud, &stats);
  if (!s.ok()) return s;
  report->input_points = stats.points_read;
  report->non_finite_dropped = stats.non_finite_dropped;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  report->stages.push_back(StageReport{"load", ms, std::to_string(paths.size()) + " file(s), " +
                                                       std::to_string(cloud.points.size()) + " points" +
                                                       (stats.non_finite_dropped ? ", " + std::to_string(stats.non_finite_dropped) + " non-finite dropped" : "")});
  report->total_ms += ms;
  if (on_stage) on_stage(report->stages.back());
  s = compileCloud(cloud, config, map, report, on_stage);
  if (!s.ok()) return s;
  map->meta.input_sha256 = stats.sha256;
  return Status::Ok();
}

}  // namespace planemap::compiler
