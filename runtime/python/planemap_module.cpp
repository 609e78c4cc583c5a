// planemap._planemap: the Python bindings (pybind11). Thin, like the CLIs: convert the
// arguments, call the library with the GIL released, convert the results. Maps are held by
// shared_ptr; every numpy array handed out is a read-only view whose base keeps its map alive.
// Failures become planemap.Error subclasses (planemap/_errors.py) carrying status and message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "planemap/common/map_io.hpp"
#include "planemap/common/map_layout.hpp"
#include "planemap/common/parameter_hint.hpp"
#include "planemap/common/status.hpp"
#include "planemap/runtime/planner.hpp"
#include "planemap/version.hpp"
#include "planner_config_yaml.hpp"
#ifdef PLANEMAP_PY_WITH_COMPILER
#include "planemap/compiler/cloud_io.hpp"
#include "planemap/compiler/config_yaml.hpp"
#include "planemap/compiler/pipeline.hpp"
#endif

namespace py = pybind11;
namespace rt = planemap::runtime;

namespace {

/// A failure on its way to Python: the planemap/_errors.py class to raise, its status, message.
struct PyFailure {
  std::string kind;     ///< "MapError", "ConfigError", "CompileError", "InputError", "PlanError", "CompilerUnavailable"
  std::string status;   ///< e.g. "checksum_failed", "start_outside_map"
  std::string message;
  py::object result = py::none();  ///< PlanError: the PlanResult
};

[[noreturn]] void raise(const std::string& kind, const planemap::Status& s) {
  throw PyFailure{kind, planemap::toString(s.code()), s.message()};
}
[[noreturn]] void raiseInput(const std::string& message) { throw PyFailure{"InputError", "invalid_argument", message}; }

/// One setting the way Python gives it: {'grid.resolution_m': 0.1}, {'gravity.up': 'auto'}.
std::string pythonSetting(const std::string& key, const std::string& value) {
  char* end = nullptr;
  std::strtod(value.c_str(), &end);
  const bool number = !value.empty() && end && *end == '\0';
  return "config={'" + key + "': " + (number ? value : "'" + value + "'") + "}";
}

/// A config error, with the default of the key it names or the nearest key to an unknown one.
[[noreturn]] void raiseConfig(const planemap::Status& s, const std::vector<planemap::ParameterDefault>& params) {
  throw PyFailure{"ConfigError", planemap::toString(s.code()),
                  s.message() + planemap::parameterHint(s.message(), params, pythonSetting, "docs/parameters*.md list every key")};
}

using SharedMap = std::shared_ptr<const planemap::Map>;

/// A read-only numpy view of `data` whose base holds `owner` (a map) alive.
template <class T>
py::array view(const SharedMap& owner, const T* data, std::vector<py::ssize_t> shape) {
  auto* keep = new SharedMap(owner);
  py::capsule base(keep, [](void* p) { delete static_cast<SharedMap*>(p); });
  py::array a(py::dtype::of<T>(), std::move(shape), {}, data, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array_t<double> vec3Array(const planemap::Vec3& v) {
  py::array_t<double> a(3);
  auto m = a.mutable_unchecked<1>();
  for (int i = 0; i < 3; ++i) m(i) = v[i];
  return a;
}

/// A plane of a loaded map: views into the map's own storage.
struct PyPlane {
  SharedMap map;
  int index = 0;
  const planemap::Plane& p() const { return map->planes[static_cast<std::size_t>(index)]; }
};

/// A loaded or compiled map.
struct PyMap {
  SharedMap map;
};

std::string statusName(rt::PlanStatus s) { return rt::toString(s); }

/// The result of a plan: figures copied out, the trajectory shared.
struct PyTrajectory {
  std::shared_ptr<const rt::Trajectory> traj;
};

struct PyPlanResult {
  std::shared_ptr<const rt::PlanResult> full;  ///< for replan (its warm start and trajectory)
  rt::Pose goal;                               ///< the query's, for replan
  rt::PlanStatus status = rt::PlanStatus::kInvalidInput;
  std::string message;
  bool warm_started = false;
  PyTrajectory trajectory;
  std::vector<int> planes;
  planemap::Vec3List search_path;
  double search_length_m = 0.0;
  rt::StageTimings timings;
  int iterations = 0, segments = 0, variables = 0, constraints = 0;
  double equality_error_m = 0.0, switch_gap_m = 0.0, length_m = 0.0, duration_s = 0.0;
  double worst_violation = 0.0;
  std::string worst_constraint;
};

std::vector<planemap::ParameterDefault> plannerDefaults() {
  std::vector<planemap::ParameterDefault> out;
  for (const rt::PlannerParameter& p : rt::plannerParameters()) out.push_back({p.key, p.default_value});
  return out;
}

class PyPlanner {
 public:
  PyPlanner(const PyMap& map, const std::string& config_json) : map_(map.map) {
    rt::PlannerConfig config;
    if (!config_json.empty()) {
      const planemap::Status s = rt::applyPlannerYaml(config_json, "planner config", &config);
      if (!s.ok()) raiseConfig(s, plannerDefaults());
    }
    const planemap::Status v = rt::validatePlannerConfig(config);
    if (!v.ok()) raiseConfig(v, plannerDefaults());
    planner_ = std::make_unique<rt::Planner>(*map_, config);
  }

  /// plan(q), or replan(q, *previous) when `previous` is given; the GIL released meanwhile.
  PyPlanResult plan(const rt::Query& q, const PyPlanResult* previous = nullptr) const {
    auto full = std::make_shared<rt::PlanResult>();
    {
      py::gil_scoped_release release;
      *full = previous ? planner_->replan(q, *previous->full) : planner_->plan(q);
    }
    const rt::PlanResult& r = *full;
    PyPlanResult out;
    out.full = full;
    out.goal = q.goal;
    out.status = r.status;
    out.message = r.message;
    out.warm_started = r.warm_started;
    out.trajectory.traj = std::shared_ptr<const rt::Trajectory>(full, &full->trajectory);
    out.planes = r.planes;
    out.search_path = r.search.path;
    out.search_length_m = r.search.cost_m;
    out.timings = r.timings;
    out.iterations = r.iterations;
    out.segments = r.segments;
    out.variables = r.variables;
    out.constraints = r.constraints;
    out.equality_error_m = r.equality_error_m;
    out.switch_gap_m = r.switch_gap_m;
    out.length_m = r.length_m;
    out.duration_s = r.duration_s;
    out.worst_violation = r.check.worstViolation();
    out.worst_constraint = r.check.worstName();
    return out;
  }

  const SharedMap& map() const { return map_; }

 private:
  SharedMap map_;
  std::unique_ptr<rt::Planner> planner_;
};

rt::Pose poseFrom(const std::vector<double>& v, const char* what) {
  if (v.size() != 4) {
    raiseInput(std::string(what) + " must be 4 numbers x, y, z, yaw (metres, radians); got " + std::to_string(v.size()));
  }
  rt::Pose p;
  p.position = planemap::Vec3(v[0], v[1], v[2]);
  p.yaw_rad = v[3];
  return p;
}

/// deadline_ms from now; 0 (or infinity) for none.
void setDeadline(double deadline_ms, rt::Query* q) {
  if (std::isnan(deadline_ms) || deadline_ms < 0) raiseInput("deadline_ms must be 0 (none) or a positive number of milliseconds");
  if (deadline_ms > 0 && std::isfinite(deadline_ms)) {
    q->deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<long long>(deadline_ms * 1000.0));
  }
}

py::dict stateDict(const rt::State& s) {
  py::dict d;
  d["t"] = s.t;
  d["plane"] = s.plane;
  d["x"] = s.position.x();
  d["y"] = s.position.y();
  d["z"] = s.position.z();
  d["yaw"] = s.yaw;
  d["pitch"] = s.pitch;
  d["roll"] = s.roll;
  d["heading_in_plane"] = s.heading_in_plane;
  d["v"] = s.v;
  d["omega"] = s.omega;
  d["accel"] = s.accel;
  return d;
}

/// Samples at every time of `times` (any shape) into a dict of arrays of that shape.
py::dict sampleArray(const rt::Trajectory& traj, const py::array_t<double, py::array::c_style | py::array::forcecast>& times) {
  const py::ssize_t n = times.size();
  std::vector<py::ssize_t> shape(times.shape(), times.shape() + times.ndim());
  static const char* kReal[] = {"t", "x", "y", "z", "yaw", "pitch", "roll", "heading_in_plane", "v", "omega", "accel"};
  constexpr int kNumReal = sizeof(kReal) / sizeof(kReal[0]);
  std::vector<py::array_t<double>> real;
  std::vector<double*> ptr;
  for (int k = 0; k < kNumReal; ++k) {
    real.emplace_back(shape);
    ptr.push_back(real.back().mutable_data());
  }
  py::array_t<std::int32_t> plane(shape);
  std::int32_t* plane_ptr = plane.mutable_data();
  const double* t = times.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    // Trajectory::sample clamps ±inf into the trajectory but returns no meaningful state for NaN.
    if (std::isnan(t[i])) raiseInput("times[" + std::to_string(i) + "] is NaN; sample needs times in seconds");
  }
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const rt::State s = traj.sample(t[i]);
      ptr[0][i] = s.t;
      ptr[1][i] = s.position.x();
      ptr[2][i] = s.position.y();
      ptr[3][i] = s.position.z();
      ptr[4][i] = s.yaw;
      ptr[5][i] = s.pitch;
      ptr[6][i] = s.roll;
      ptr[7][i] = s.heading_in_plane;
      ptr[8][i] = s.v;
      ptr[9][i] = s.omega;
      ptr[10][i] = s.accel;
      plane_ptr[i] = s.plane;
    }
  }
  py::dict d;
  for (int k = 0; k < kNumReal; ++k) d[kReal[k]] = real[static_cast<std::size_t>(k)];
  d["plane"] = plane;
  return d;
}

PyMap loadMap(const std::string& path, const std::string& trusted_key_path) {
  auto map = std::make_shared<planemap::Map>();
  planemap::Status s;
  {
    py::gil_scoped_release release;
    planemap::MapReadOptions options;
    if (!trusted_key_path.empty()) {
      planemap::PublicKey key;
      s = planemap::readPublicKeyFile(trusted_key_path, &key);
      options.trusted_key = key;
    }
    if (s.ok()) s = planemap::readMap(path, map.get(), options);
  }
  if (!s.ok()) raise("MapError", s);
  return PyMap{map};
}

#ifdef PLANEMAP_PY_WITH_COMPILER
planemap::compiler::CompilerConfig compilerConfig(const std::string& config_json) {
  planemap::compiler::CompilerConfig config;
  if (!config_json.empty()) {
    const planemap::Status s = planemap::compiler::applyConfigYaml(config_json, "compiler config", &config);
    if (!s.ok()) {
      std::vector<planemap::ParameterDefault> params;
      for (const auto& p : planemap::compiler::compilerParameters()) params.push_back({p.key, p.default_value});
      raiseConfig(s, params);
    }
  }
  return config;
}

py::tuple compileResult(planemap::Map&& map, const planemap::compiler::CompileReport& report) {
  py::list stages;
  for (const auto& st : report.stages) {
    py::dict d;
    d["name"] = st.name;
    d["ms"] = st.ms;
    d["summary"] = st.summary;
    stages.append(d);
  }
  py::dict rep;
  rep["stages"] = stages;
  rep["input_points"] = report.input_points;
  rep["non_finite_dropped"] = report.non_finite_dropped;
  rep["analysed_points"] = report.analysed_points;
  rep["total_ms"] = report.total_ms;
  return py::make_tuple(PyMap{std::make_shared<const planemap::Map>(std::move(map))}, rep);
}
#endif

#ifndef PLANEMAP_PY_WITH_COMPILER
[[noreturn]] void noCompiler() {
  throw PyFailure{"CompilerUnavailable", "unavailable",
                  "this planemap module was built without the compiler (PLANEMAP_BUILD_COMPILER=OFF); "
                  "rebuild with -DPLANEMAP_BUILD_COMPILER=ON to compile clouds, or load a map compiled by planemapc"};
}
#endif

py::tuple compilePoints(const py::array& points_in, const std::string& config_json) {
#ifdef PLANEMAP_PY_WITH_COMPILER
  if (points_in.ndim() != 2 || points_in.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < points_in.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(points_in.shape(i));
    raiseInput("points must be an array of shape (N, 3) (x, y, z in metres); got shape " + shape + ")");
  }
  const auto pts = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points_in);
  if (!pts) raiseInput("points must be numbers");
  const auto config = compilerConfig(config_json);
  planemap::compiler::PointCloud cloud;
  const double* d = pts.data();
  const py::ssize_t n = pts.shape(0);
  cloud.points.reserve(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    const planemap::compiler::Point3f p(static_cast<float>(d[3 * i]), static_cast<float>(d[3 * i + 1]),
                                        static_cast<float>(d[3 * i + 2]));
    if (p.allFinite()) cloud.points.push_back(p);  // as the cloud readers do: non-finite points dropped
  }
  planemap::Map map;
  planemap::compiler::CompileReport report;
  planemap::Status s;
  {
    py::gil_scoped_release release;
    s = planemap::compiler::compileCloud(cloud, config, &map, &report);
  }
  if (!s.ok()) raise("CompileError", s);
  report.non_finite_dropped = static_cast<std::size_t>(n) - cloud.points.size();
  report.input_points = static_cast<std::size_t>(n);
  return compileResult(std::move(map), report);
#else
  (void)points_in;
  (void)config_json;
  noCompiler();
#endif
}

py::tuple compileFiles(const std::vector<std::string>& paths, const std::string& config_json) {
#ifdef PLANEMAP_PY_WITH_COMPILER
  if (paths.empty()) raiseInput("compile_files needs at least one cloud file (.pcd .ply .xyz .txt .csv)");
  const auto config = compilerConfig(config_json);
  planemap::Map map;
  planemap::compiler::CompileReport report;
  planemap::Status s;
  {
    py::gil_scoped_release release;
    s = planemap::compiler::compileFiles(paths, config, &map, &report);
  }
  if (!s.ok()) raise("CompileError", s);
  return compileResult(std::move(map), report);
#else
  (void)paths;
  (void)config_json;
  noCompiler();
#endif
}

py::array_t<float> readCloud(const std::string& path) {
#ifdef PLANEMAP_PY_WITH_COMPILER
  planemap::compiler::PointCloud cloud;
  planemap::compiler::CloudLoadStats stats;
  planemap::Status s;
  {
    py::gil_scoped_release release;
    s = planemap::compiler::loadCloudFile(path, &cloud, &stats);
  }
  if (!s.ok()) raise("CompileError", s);
  py::array_t<float> out({static_cast<py::ssize_t>(cloud.points.size()), py::ssize_t{3}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = cloud.points[i][k];
  }
  return out;
#else
  (void)path;
  noCompiler();
#endif
}

}  // namespace

PYBIND11_MODULE(_planemap, m) {
  m.doc() = "planemap: compile building clouds into plane maps, load them, plan trajectories";
  m.attr("__version__") = PLANEMAP_VERSION_STRING;
  m.attr("FORMAT_VERSION") = py::make_tuple(planemap::kFormatVersionMajor, planemap::kFormatVersionMinor);
#ifdef PLANEMAP_PY_WITH_COMPILER
  m.attr("HAS_COMPILER") = true;
#else
  m.attr("HAS_COMPILER") = false;
#endif

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const PyFailure& f) {
      py::object errors = py::module_::import("planemap._errors");
      py::object cls = errors.attr(f.kind.c_str());
      py::object exc = cls(f.status, f.message);
      if (!f.result.is_none()) exc.attr("result") = f.result;
      PyErr_SetObject(cls.ptr(), exc.ptr());
    } catch (const planemap::Error& e) {
      py::object errors = py::module_::import("planemap._errors");
      py::object cls = errors.attr("Error");
      PyErr_SetObject(cls.ptr(), cls(planemap::toString(e.status().code()), e.status().message()).ptr());
    }
  });

  py::class_<PyPlane>(m, "Plane", "A traversable plane of a map; every array is a read-only view into the map")
      .def_property_readonly("id", [](const PyPlane& p) { return p.p().id; })
      .def_property_readonly("kind", [](const PyPlane& p) { return std::string(planemap::toString(p.p().kind)); },
                             "'floor', 'ramp' or 'stair'")
      .def_property_readonly("inclination_rad", [](const PyPlane& p) { return p.p().inclination_rad; })
      .def_property_readonly("normal", [](const PyPlane& p) { return vec3Array(p.p().normal()); }, "upward unit normal (world)")
      .def_property_readonly("offset", [](const PyPlane& p) { return p.p().offset(); }, "d of n.x = d [m]")
      .def_property_readonly("world_from_plane",
                             [](const PyPlane& p) {
                               py::array_t<double> a({4, 4});
                               auto w = a.mutable_unchecked<2>();
                               const planemap::Mat4 mat = p.p().world_from_plane.matrix();
                               for (int r = 0; r < 4; ++r)
                                 for (int c = 0; c < 4; ++c) w(r, c) = mat(r, c);
                               return a;
                             },
                             "4x4 homogeneous transform, plane frame to world [m]")
      .def_property_readonly("polygon",
                             [](const PyPlane& p) {
                               const auto& poly = p.p().polygon;
                               return view(p.map, poly.empty() ? nullptr : poly[0].data(),
                                           {static_cast<py::ssize_t>(poly.size()), 2});
                             },
                             "(P, 2) convex boundary, counter-clockwise, plane frame [m]")
      .def_property_readonly("polygon_world",
                             [](const PyPlane& p) {
                               const auto& pl = p.p();
                               py::array_t<double> a({static_cast<py::ssize_t>(pl.polygon.size()), py::ssize_t{3}});
                               auto w = a.mutable_unchecked<2>();
                               for (std::size_t i = 0; i < pl.polygon.size(); ++i) {
                                 const planemap::Vec3 q = pl.world_from_plane * planemap::Vec3(pl.polygon[i].x(), pl.polygon[i].y(), 0);
                                 for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = q[k];
                               }
                               return a;
                             },
                             "(P, 3) the boundary in world coordinates [m]")
      .def_property_readonly("grid_origin", [](const PyPlane& p) { return view(p.map, p.p().grid.origin_m.data(), {2}); },
                             "plane-frame corner of cell (0, 0) [m]")
      .def_property_readonly("resolution_m", [](const PyPlane& p) { return p.p().grid.resolution_m; }, "cell edge [m]")
      .def_property_readonly("shape", [](const PyPlane& p) { return py::make_tuple(p.p().grid.rows, p.p().grid.cols); },
                             "(rows, cols) of the grid: rows along plane y, columns along plane x")
      .def_property_readonly("states",
                             [](const PyPlane& p) {
                               const auto& g = p.p().grid;
                               return view(p.map, g.states.data(), {g.rows, g.cols});
                             },
                             "(rows, cols) uint8 cell states (planemap.CELL_STATES names them)")
      .def_property_readonly("esdf",
                             [](const PyPlane& p) {
                               const auto& g = p.p().grid;
                               return view(p.map, g.esdf_m.data(), {g.rows, g.cols});
                             },
                             "(rows, cols) float32 signed distance to the nearest obstacle [m]")
      .def("__repr__", [](const PyPlane& p) {
        return "<planemap.Plane " + std::to_string(p.p().id) + " " + planemap::toString(p.p().kind) + " " +
               std::to_string(p.p().grid.rows) + "x" + std::to_string(p.p().grid.cols) + ">";
      });

  py::class_<PyMap>(m, "Map", "A plane-graph map (planemap.load_map or planemap.compile)")
      .def_property_readonly("planes",
                             [](const PyMap& pm) {
                               py::list l;
                               for (std::size_t i = 0; i < pm.map->planes.size(); ++i) l.append(PyPlane{pm.map, static_cast<int>(i)});
                               return l;
                             })
      .def_property_readonly("connections",
                             [](const PyMap& pm) {
                               const auto& cs = pm.map->connections;
                               const auto n = static_cast<py::ssize_t>(cs.size());
                               py::array_t<std::int32_t> planes({n, py::ssize_t{2}});
                               py::array_t<double> ends({n, py::ssize_t{2}, py::ssize_t{3}});
                               auto pw = planes.mutable_unchecked<2>();
                               auto ew = ends.mutable_unchecked<3>();
                               py::list status;
                               for (py::ssize_t i = 0; i < n; ++i) {
                                 const auto& c = cs[static_cast<std::size_t>(i)];
                                 pw(i, 0) = c.plane_a;
                                 pw(i, 1) = c.plane_b;
                                 for (int k = 0; k < 3; ++k) {
                                   ew(i, 0, k) = c.endpoint0[k];
                                   ew(i, 1, k) = c.endpoint1[k];
                                 }
                                 status.append(planemap::toString(c.status));
                               }
                               py::dict d;
                               d["planes"] = planes;
                               d["endpoints"] = ends;
                               d["status"] = status;
                               return d;
                             },
                             "dict: planes (C, 2) int32, endpoints (C, 2, 3) world [m], status (list of C names)")
      .def_property_readonly("graph",
                             [](const PyMap& pm) {
                               const auto& vs = pm.map->vertices;
                               const auto& es = pm.map->edges;
                               const auto nv = static_cast<py::ssize_t>(vs.size());
                               const auto ne = static_cast<py::ssize_t>(es.size());
                               py::array_t<double> pos({nv, py::ssize_t{3}});
                               py::array_t<std::int32_t> conn(nv), ev({ne, py::ssize_t{2}}), ep(ne);
                               py::array_t<double> cost(ne);
                               auto pw = pos.mutable_unchecked<2>();
                               auto cw = conn.mutable_unchecked<1>();
                               for (py::ssize_t i = 0; i < nv; ++i) {
                                 for (int k = 0; k < 3; ++k) pw(i, k) = vs[static_cast<std::size_t>(i)].position[k];
                                 cw(i) = vs[static_cast<std::size_t>(i)].connection;
                               }
                               auto evw = ev.mutable_unchecked<2>();
                               auto epw = ep.mutable_unchecked<1>();
                               auto cow = cost.mutable_unchecked<1>();
                               for (py::ssize_t i = 0; i < ne; ++i) {
                                 const auto& e = es[static_cast<std::size_t>(i)];
                                 evw(i, 0) = e.vertex_a;
                                 evw(i, 1) = e.vertex_b;
                                 epw(i) = e.plane;
                                 cow(i) = e.cost_m;
                               }
                               py::dict d;
                               d["vertices"] = pos;
                               d["vertex_connection"] = conn;
                               d["edges"] = ev;
                               d["edge_plane"] = ep;
                               d["edge_cost_m"] = cost;
                               return d;
                             },
                             "dict: vertices (V, 3) world [m], vertex_connection (V,), edges (E, 2) vertex indices, "
                             "edge_plane (E,), edge_cost_m (E,) [m]")
      .def_property_readonly("meta",
                             [](const PyMap& pm) {
                               const auto& mt = pm.map->meta;
                               py::dict d;
                               d["frame_id"] = mt.frame_id;
                               d["compiler_version"] = mt.compiler_version;
                               d["input_sha256"] = mt.input_sha256;
                               d["config_yaml"] = mt.config_yaml;
                               d["up"] = vec3Array(mt.up);
                               return d;
                             })
      .def("save",
           [](const PyMap& pm, const py::object& path_like) {
             const std::string path = py::str(py::module_::import("os").attr("fspath")(path_like));
             planemap::Status s;
             {
               py::gil_scoped_release release;
               s = planemap::writeMap(*pm.map, path);
             }
             if (!s.ok()) raise("MapError", s);
           },
           py::arg("path"), "Writes the map file (a str or path-like; validated, written atomically)")
      .def("__repr__", [](const PyMap& pm) {
        return "<planemap.Map " + std::to_string(pm.map->planes.size()) + " planes, " +
               std::to_string(pm.map->connections.size()) + " connections, " + std::to_string(pm.map->vertices.size()) +
               " vertices, " + std::to_string(pm.map->edges.size()) + " edges>";
      });

  py::class_<PyTrajectory>(m, "Trajectory", "The optimised trajectory; sample it at any time")
      .def_property_readonly("duration", [](const PyTrajectory& t) { return t.traj->duration(); }, "[s]")
      .def_property_readonly("length", [](const PyTrajectory& t) { return t.traj->length(); }, "[m]")
      .def_property_readonly("empty", [](const PyTrajectory& t) { return t.traj->empty(); })
      .def_property_readonly("segments", [](const PyTrajectory& t) { return t.traj->segments().size(); })
      .def("_sample_one",
           [](const PyTrajectory& t, double time) {
             if (std::isnan(time)) raiseInput("the time is NaN; sample needs a time in seconds");
             return stateDict(t.traj->sample(time));
           })
      .def("_sample_array",
           [](const PyTrajectory& t, const py::array_t<double, py::array::c_style | py::array::forcecast>& times) {
             return sampleArray(*t.traj, times);
           });

  py::class_<PyPlanResult>(m, "PlanResult", "What Planner.plan returns")
      .def_property_readonly("status", [](const PyPlanResult& r) { return statusName(r.status); },
                             "'ok' or a failure: invalid_input, start_outside_map, goal_outside_map, start_occupied, "
                             "goal_occupied, no_valid_path, timed_out, optimization_failed, constraint_violated, ...")
      .def_property_readonly("ok", [](const PyPlanResult& r) { return r.status == rt::PlanStatus::kOk; })
      .def_readonly("message", &PyPlanResult::message)
      .def_readonly("warm_started", &PyPlanResult::warm_started, "Planner.replan started from the previous solution")
      .def_readonly("trajectory", &PyPlanResult::trajectory)
      .def_readonly("planes", &PyPlanResult::planes, "plane sequence, start plane first")
      .def_property_readonly("search_path",
                             [](const PyPlanResult& r) {
                               py::array_t<double> a({static_cast<py::ssize_t>(r.search_path.size()), py::ssize_t{3}});
                               auto w = a.mutable_unchecked<2>();
                               for (std::size_t i = 0; i < r.search_path.size(); ++i)
                                 for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = r.search_path[i][k];
                               return a;
                             },
                             "(N, 3) the searched grid path, world [m]")
      .def_readonly("search_length_m", &PyPlanResult::search_length_m)
      .def_property_readonly("timings",
                             [](const PyPlanResult& r) {
                               py::dict d;
                               d["locate_ms"] = r.timings.locate_ms;
                               d["search_ms"] = r.timings.search_ms;
                               d["optimize_ms"] = r.timings.optimize_ms;
                               return d;
                             })
      .def_readonly("iterations", &PyPlanResult::iterations)
      .def_readonly("segments", &PyPlanResult::segments)
      .def_readonly("variables", &PyPlanResult::variables)
      .def_readonly("constraints", &PyPlanResult::constraints)
      .def_readonly("equality_error_m", &PyPlanResult::equality_error_m)
      .def_readonly("switch_gap_m", &PyPlanResult::switch_gap_m)
      .def_readonly("length_m", &PyPlanResult::length_m)
      .def_readonly("duration_s", &PyPlanResult::duration_s)
      .def_readonly("worst_constraint_violation", &PyPlanResult::worst_violation)
      .def_readonly("worst_constraint", &PyPlanResult::worst_constraint)
      .def("__repr__", [](const PyPlanResult& r) {
        return "<planemap.PlanResult " + statusName(r.status) + ": " + r.message + ">";
      });

  py::class_<PyPlanner>(m, "_Planner")
      .def(py::init<const PyMap&, const std::string&>(), py::arg("map"), py::arg("config_json"))
      .def("_plan",
           [](const PyPlanner& pl, const std::vector<double>& start, const std::vector<double>& goal, double start_v,
              double start_omega, double deadline_ms) {
             rt::Query q;
             q.start = poseFrom(start, "start");
             q.goal = poseFrom(goal, "goal");
             q.start_v_mps = start_v;
             q.start_omega_radps = start_omega;
             setDeadline(deadline_ms, &q);
             return pl.plan(q);
           })
      .def("_replan",
           [](const PyPlanner& pl, const std::vector<double>& start, const PyPlanResult& previous, double start_v,
              double start_omega, double deadline_ms) {
             if (!previous.full) raiseInput("replan needs a PlanResult of this planner");
             rt::Query q;
             q.start = poseFrom(start, "start");
             q.goal = previous.goal;
             q.start_v_mps = start_v;
             q.start_omega_radps = start_omega;
             setDeadline(deadline_ms, &q);
             return pl.plan(q, &previous);
           })
      .def_property_readonly("map", [](const PyPlanner& pl) { return PyMap{pl.map()}; });

  m.def("_load_map", &loadMap, py::arg("path"), py::arg("trusted_key") = std::string());
  m.def("_compile", &compilePoints, py::arg("points"), py::arg("config_json"));
  m.def("_compile_files", &compileFiles, py::arg("paths"), py::arg("config_json"));
  m.def("_read_cloud", &readCloud, py::arg("path"));
}
