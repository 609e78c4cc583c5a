#include "planemap/compiler/report_html.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "file_output.hpp"
#include "planemap/compiler/render.hpp"

namespace planemap::compiler {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double r3(double v) { return std::round(v * 1000.0) / 1000.0; }

/// The scene's geometry as compact arrays: flat xyz lists and 0..255 colours.
nlohmann::json sceneData(const ReportInputs& in) {
  const Map& map = *in.map;
  nlohmann::json d;
  // Planes: one indexed mesh per plane (corners shared, two triangles per Safe / Interline
  // cell), coloured by kind.
  nlohmann::json planes = nlohmann::json::array();
  for (const Plane& p : map.planes) {
    const CellMesh mesh = drivableMesh(p);
    if (mesh.triangles.empty()) continue;
    unsigned char c[3];
    kindColour(p.kind, c);
    std::vector<double> pos;
    for (const Vec3& w : mesh.vertices) pos.insert(pos.end(), {r3(w.x()), r3(w.y()), r3(w.z())});
    planes.push_back({{"colour", {c[2], c[1], c[0]}}, {"position", pos}, {"index", mesh.triangles}});
  }
  d["planes"] = planes;
  std::vector<double> pos;
  std::vector<int> col;
  // ESDF: a point per free cell (every second cell on large maps), coloured by distance.
  std::size_t free_cells = 0;
  for (const Plane& p : map.planes)
    for (float e : p.grid.esdf_m) free_cells += e > 0.0f;
  const int stride = free_cells > 150000 ? 2 : 1;
  for (const Plane& p : map.planes)
    for (int r = 0; r < p.grid.rows; r += stride)
      for (int k = 0; k < p.grid.cols; k += stride) {
        const float e = p.grid.esdf_m[p.grid.index(r, k)];
        if (!(e > 0.0f)) continue;
        unsigned char c[3];
        esdfColour(e, 2.0, c);
        const Vec2 xy = p.grid.cellCenter(r, k);
        const Vec3 w = p.world_from_plane * Vec3(xy.x(), xy.y(), 0.02);
        pos.insert(pos.end(), {r3(w.x()), r3(w.y()), r3(w.z())});
        col.insert(col.end(), {c[2], c[1], c[0]});
      }
  d["esdf"] = {{"position", pos}, {"colour", col}};
  // Graph: connection lines, edges as straight segments between their vertices, vertices.
  pos.clear();
  for (const Connection& c : map.connections)
    pos.insert(pos.end(), {r3(c.endpoint0.x()), r3(c.endpoint0.y()), r3(c.endpoint0.z()), r3(c.endpoint1.x()),
                           r3(c.endpoint1.y()), r3(c.endpoint1.z())});
  d["lines"] = pos;
  pos.clear();
  for (const GraphEdge& e : map.edges)
    for (int v : {e.vertex_a, e.vertex_b}) {
      const Vec3& w = map.vertices[static_cast<std::size_t>(v)].position;
      pos.insert(pos.end(), {r3(w.x()), r3(w.y()), r3(w.z())});
    }
  d["edges"] = pos;
  pos.clear();
  for (const GraphVertex& v : map.vertices) pos.insert(pos.end(), {r3(v.position.x()), r3(v.position.y()), r3(v.position.z())});
  d["vertices"] = pos;
  // Cloud sample.
  pos.clear();
  for (const Eigen::Vector3f& p : in.cloud_sample) pos.insert(pos.end(), {r3(p.x()), r3(p.y()), r3(p.z())});
  d["cloud"] = pos;
  // Trajectory and its samples for the speed plot.
  if (in.trajectory) {
    nlohmann::json t = {{"t", nlohmann::json::array()}, {"v", nlohmann::json::array()}, {"omega", nlohmann::json::array()},
                        {"v_limit", nlohmann::json::array()}, {"omega_limit", nlohmann::json::array()},
                        {"plane", nlohmann::json::array()}, {"position", nlohmann::json::array()}};
    for (const TrajectorySample& s : in.trajectory->samples) {
      t["t"].push_back(r3(s.t));
      t["v"].push_back(r3(s.v));
      t["omega"].push_back(r3(s.omega));
      t["v_limit"].push_back(r3(s.v_limit));
      t["omega_limit"].push_back(r3(s.omega_limit));
      t["plane"].push_back(s.plane);
      for (double v : {s.position.x(), s.position.y(), s.position.z() + 0.05}) t["position"].push_back(r3(v));
    }
    nlohmann::json path = nlohmann::json::array();
    for (const Vec3& p : in.trajectory->search_path)
      for (double v : {p.x(), p.y(), p.z() + 0.04}) path.push_back(r3(v));
    t["search_path"] = path;
    d["trajectory"] = t;
  }
  return d;
}

const char* kStyle = R"css(
body { margin: 0; font: 13px/1.4 sans-serif; display: flex; height: 100vh; }
#side { width: 380px; overflow-y: auto; padding: 10px 14px; box-sizing: border-box; border-right: 1px solid #ccc; }
#view { flex: 1; position: relative; }
#view canvas { display: block; }
h1 { font-size: 17px; margin: 4px 0 8px; } h2 { font-size: 14px; margin: 14px 0 6px; }
table { border-collapse: collapse; width: 100%; } td, th { border-bottom: 1px solid #eee; padding: 2px 4px; text-align: left; }
#status { font-size: 12px; color: #555; } label { display: block; }
)css";

/// The page's own script: builds the three.js scene from DATA, draws the speed profile,
/// fills the tables, then checks that the canvas shows something and records it.
const char* kScript = R"js(
(function () {
  const D = DATA;
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(view.clientWidth, view.clientHeight);
  renderer.setClearColor(0xffffff, 1);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.up = new THREE.Vector3(0, 0, 1);
  const camera = new THREE.PerspectiveCamera(45, view.clientWidth / view.clientHeight, 0.1, 5000);
  camera.up.set(0, 0, 1);
  const layers = {};
  function floats(a) { return new Float32Array(a); }
  function colours(a) { const c = new Float32Array(a.length); for (let i = 0; i < a.length; ++i) c[i] = a[i] / 255; return c; }
  function geometry(pos, col) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(floats(pos), 3));
    if (col) g.setAttribute('color', new THREE.BufferAttribute(colours(col), 3));
    return g;
  }
  function add(name, obj) { layers[name] = layers[name] || new THREE.Group(); layers[name].add(obj); scene.add(layers[name]); }
  for (const p of D.planes) {
    const g = geometry(p.position);
    g.setIndex(p.index);
    const colour = new THREE.Color(p.colour[0] / 255, p.colour[1] / 255, p.colour[2] / 255);
    add('planes', new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: colour, side: THREE.DoubleSide })));
  }
  if (D.esdf.position.length)
    add('esdf', new THREE.Points(geometry(D.esdf.position, D.esdf.colour), new THREE.PointsMaterial({ size: 0.08, vertexColors: true })));
  if (D.cloud.length)
    add('cloud', new THREE.Points(geometry(D.cloud), new THREE.PointsMaterial({ size: 0.03, color: 0x555555 })));
  if (D.lines.length) add('graph', new THREE.LineSegments(geometry(D.lines), new THREE.LineBasicMaterial({ color: 0x000000 })));
  if (D.edges.length) add('graph', new THREE.LineSegments(geometry(D.edges), new THREE.LineBasicMaterial({ color: 0xe02828 })));
  if (D.vertices.length)
    add('graph', new THREE.Points(geometry(D.vertices), new THREE.PointsMaterial({ size: 0.25, color: 0xe02828 })));
  const T = D.trajectory;
  if (T) {
    const vmax = Math.max(0.01, ...T.v_limit, ...T.v.map(Math.abs));
    const col = [];
    for (const v of T.v) { const c = new THREE.Color(); c.setHSL(0.66 * (1 - Math.min(1, Math.abs(v) / vmax)), 1, 0.45); col.push(c.r * 255, c.g * 255, c.b * 255); }
    add('trajectory', new THREE.Line(geometry(T.position, col), new THREE.LineBasicMaterial({ vertexColors: true })));
    if (T.search_path.length) add('trajectory', new THREE.Line(geometry(T.search_path), new THREE.LineBasicMaterial({ color: 0x3caa3c })));
  }
  // Frame the scene.
  const box = new THREE.Box3().setFromObject(scene);
  const centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3()).length() || 10;
  camera.position.set(centre.x - 0.55 * size, centre.y - 0.75 * size, centre.z + 0.6 * size);
  camera.lookAt(centre);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  function draw() { renderer.render(scene, camera); }
  controls.addEventListener('change', draw);
  window.addEventListener('resize', () => {
    renderer.setSize(view.clientWidth, view.clientHeight);
    camera.aspect = view.clientWidth / view.clientHeight;
    camera.updateProjectionMatrix();
    draw();
  });
  // Layer toggles.
  const toggles = document.getElementById('layers');
  for (const name of ['cloud', 'planes', 'esdf', 'graph', 'trajectory']) {
    const label = document.createElement('label');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.id = 'layer-' + name;
    box.checked = !!layers[name] && name !== 'esdf';
    box.disabled = !layers[name];
    if (layers[name]) layers[name].visible = box.checked;
    box.addEventListener('change', () => { layers[name].visible = box.checked; draw(); });
    label.appendChild(box);
    label.appendChild(document.createTextNode(' ' + name + (layers[name] ? '' : ' (not in this report)')));
    toggles.appendChild(label);
  }
  draw();
  // Speed profile on a 2D canvas.
  const plot = document.getElementById('speed');
  if (T && plot) {
    const g = plot.getContext('2d'), W = plot.width, H = plot.height, tmax = T.t[T.t.length - 1] || 1;
    const panels = [{ key: 'v', lim: 'v_limit', y0: 10, y1: H / 2 - 12, name: 'v [m/s]' },
                    { key: 'omega', lim: 'omega_limit', y0: H / 2 + 12, y1: H - 20, name: 'omega [rad/s]' }];
    g.fillStyle = '#fff'; g.fillRect(0, 0, W, H); g.font = '11px sans-serif';
    for (const p of panels) {
      const vals = T[p.key].concat(T[p.lim].filter(x => x >= 0)).concat(T[p.lim].filter(x => x >= 0).map(x => -x));
      const hi = Math.max(0.1, ...vals) * 1.1, lo = Math.min(0, ...vals) * 1.1;
      const X = t => 40 + (W - 50) * t / tmax, Y = v => p.y1 - (p.y1 - p.y0) * (v - lo) / (hi - lo);
      g.strokeStyle = '#000'; g.strokeRect(40, p.y0, W - 50, p.y1 - p.y0); g.fillStyle = '#000'; g.fillText(p.name, 44, p.y0 + 12);
      g.fillText(hi.toFixed(2), 2, p.y0 + 8); g.fillText(lo.toFixed(2), 2, p.y1);
      g.strokeStyle = '#bbb';
      for (let i = 1; i < T.t.length; ++i) if (T.plane[i] !== T.plane[i - 1]) { g.beginPath(); g.moveTo(X(T.t[i]), p.y0); g.lineTo(X(T.t[i]), p.y1); g.stroke(); }
      const curve = (f, colour, dash) => { g.strokeStyle = colour; g.setLineDash(dash); g.beginPath(); T.t.forEach((t, i) => (i ? g.lineTo : g.moveTo).call(g, X(t), Y(f(i)))); g.stroke(); g.setLineDash([]); };
      if (T[p.lim][0] >= 0) { curve(i => T[p.lim][i], '#d42828', [5, 4]); if (p.key === 'omega') curve(i => -T[p.lim][i], '#d42828', [5, 4]); }
      curve(i => T[p.key][i], '#1a5ac8', []);
    }
  }
  // Self-check: how many pixels of the canvas differ from the background.
  const gl = renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let painted = 0;
  for (let i = 0; i < px.length; i += 16) if (px[i] < 250 || px[i + 1] < 250 || px[i + 2] < 250) ++painted;
  document.body.dataset.painted = String(painted);
  document.body.dataset.canvas = w + 'x' + h;
  document.getElementById('status').textContent = 'scene drawn: ' + painted + ' of ' + (w * h / 4) + ' sampled pixels painted';
})();
)js";

}  // namespace

std::string findThreejsDir() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("PLANEMAP_THREEJS_DIR")) candidates.push_back(env);
#ifdef PLANEMAP_THREEJS_BUILD_DIR
  candidates.push_back(PLANEMAP_THREEJS_BUILD_DIR);
#endif
#ifdef PLANEMAP_THREEJS_INSTALL_DIR
  candidates.push_back(PLANEMAP_THREEJS_INSTALL_DIR);
#endif
  for (const std::string& d : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(std::filesystem::path(d) / "three.min.js", ec) &&
        std::filesystem::is_regular_file(std::filesystem::path(d) / "OrbitControls.js", ec))
      return d;
  }
  return "";
}

Status writeReportHtml(const ReportInputs& in, const std::string& path) {
  if (!in.map) return Status(StatusCode::kInvalidArgument, "report: no map");
  if (in.threejs_dir.empty())
    return Status(StatusCode::kNotFound,
                  "report: three.js is not available (it is fetched from the npm registry at build time; install npm and rerun scripts/build, or set PLANEMAP_THREEJS_DIR)");
  const std::string three = readText(in.threejs_dir + "/three.min.js");
  const std::string orbit = readText(in.threejs_dir + "/OrbitControls.js");
  if (three.empty() || orbit.empty()) return Status(StatusCode::kIoError, "report: cannot read three.js from '" + in.threejs_dir + "'");
  // Tables.
  std::ostringstream tables;
  const nlohmann::json inspect = nlohmann::json::parse(in.inspect_json.empty() ? "{}" : in.inspect_json, nullptr, false);
  tables << "<h2>Map</h2><table>";
  if (inspect.is_object()) {
    const auto& bytes = inspect.value("bytes", nlohmann::json::object());
    tables << "<tr><td>planes</td><td>" << inspect.value("planes", nlohmann::json::array()).size() << "</td></tr>"
           << "<tr><td>connections</td><td>" << inspect.value("connections", nlohmann::json::array()).size() << "</td></tr>"
           << "<tr><td>graph</td><td>" << in.map->vertices.size() << " vertices, " << in.map->edges.size() << " edges</td></tr>"
           << "<tr><td>file size</td><td>" << bytes.value("total", 0) / 1024.0 << " KB</td></tr>"
           << "<tr><td>compiler</td><td>" << inspect.value("compiler_version", std::string()) << "</td></tr>";
  }
  tables << "</table><h2>Planes</h2><table><tr><th>id</th><th>kind</th><th>incl. [deg]</th><th>Safe [m&sup2;]</th><th>grid</th></tr>";
  if (inspect.is_object())
    for (const auto& p : inspect.value("planes", nlohmann::json::array())) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "<tr><td>%d</td><td>%s</td><td>%.1f</td><td>%.1f</td><td>%dx%d</td></tr>", p.value("id", 0),
                    p.value("kind", std::string()).c_str(), p.value("inclination_deg", 0.0), p.value("area_m2", 0.0),
                    p["grid"].value("rows", 0), p["grid"].value("cols", 0));
      tables << buf;
    }
  tables << "</table><h2>Compile stages</h2>";
  const nlohmann::json stats = nlohmann::json::parse(in.build_stats_json.empty() ? "{}" : in.build_stats_json, nullptr, false);
  if (stats.is_object() && stats.contains("stages")) {
    tables << "<table><tr><th>stage</th><th>ms</th><th>counts</th></tr>";
    for (const auto& s : stats["stages"]) {
      char buf[512];
      std::snprintf(buf, sizeof buf, "<tr><td>%s</td><td>%.1f</td><td>%s</td></tr>", s.value("name", std::string()).c_str(),
                    s.value("ms", 0.0), s.value("summary", std::string()).c_str());
      tables << buf;
    }
    tables << "<tr><td><b>total</b></td><td><b>" << stats.value("total_ms", 0.0) << "</b></td><td></td></tr></table>";
  } else {
    tables << "<p>(not given: pass <code>--stats</code> from <code>planemapc build --stats FILE</code>)</p>";
  }
  if (in.trajectory) {
    tables << "<h2>Trajectory</h2><table>";
    for (const auto& [k, v] : in.trajectory->plan_info) tables << "<tr><td>" << k << "</td><td>" << v << "</td></tr>";
    tables << "<tr><td>samples</td><td>" << in.trajectory->samples.size() << "</td></tr></table>";
    tables << "<h2>Speed profile</h2><canvas id=\"speed\" width=\"350\" height=\"260\"></canvas>"
           << "<div id=\"status-legend\">blue: v and omega; red dashed: limits in force; grey: plane switches</div>";
  }
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>planemap report: " << in.title
       << "</title>\n<style>" << kStyle << "</style>\n"
       << "<script>window.__errors = []; function __record(m) { window.__errors.push(String(m)); "
          "if (document.body) { document.body.dataset.errors = String(window.__errors.length); document.body.dataset.lastError = String(m); } }\n"
          "window.addEventListener('error', e => __record(e.message)); window.addEventListener('unhandledrejection', e => __record(e.reason));\n"
          "const __consoleError = console.error; console.error = function (...a) { __record(a.join(' ')); __consoleError.apply(console, a); };</script>\n"
       << "</head><body data-errors=\"0\">\n<div id=\"side\"><h1>planemap report</h1><div>" << in.title << "</div>"
       << "<h2>Layers</h2><div id=\"layers\"></div><div id=\"status\">drawing...</div>" << tables.str() << "</div>\n"
       << "<div id=\"view\"></div>\n"
       << "<script>/* three.js r147, MIT licence, https://threejs.org (inlined: nothing is fetched) */\n" << three << "\n</script>\n"
       << "<script>\n" << orbit << "\n</script>\n"
       << "<script>const DATA = " << sceneData(in).dump() << ";</script>\n"
       << "<script>" << kScript << "</script>\n</body></html>\n";
  return writeFileAtomically(path, html.str());
}

}  // namespace planemap::compiler
