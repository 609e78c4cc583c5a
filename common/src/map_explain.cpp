#include "planemap/common/map_explain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

#include "planemap/common/geometry.hpp"

namespace planemap {
namespace {

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

std::string planeName(const Map& map, int p) {
  return "plane " + std::to_string(p) + " (" + toString(map.planes[static_cast<std::size_t>(p)].kind) + ")";
}

std::string at(const Vec3& x) { return fmt("(%.2f, %.2f, %.2f)", x.x(), x.y(), x.z()); }

/// ESDF and state of the cell under world point x in plane p; false outside the grid.
bool cellAt(const Plane& p, const Vec3& x, double* esdf, CellState* state) {
  const Vec3 q = p.world_from_plane.inverse() * x;
  int r, c;
  if (!p.grid.cellOf(q.head<2>(), &r, &c)) return false;
  *esdf = p.grid.esdf_m[p.grid.index(r, c)];
  *state = p.grid.state(r, c);
  return true;
}

/// Why a line with no usable vertex is not joined, with the figures.
std::string lineReason(const Map& map, const Connection& c, const ExplainConfig& config, Vec3* where) {
  const Plane& a = map.planes[static_cast<std::size_t>(c.plane_a)];
  const Plane& b = map.planes[static_cast<std::size_t>(c.plane_b)];
  *where = 0.5 * (c.endpoint0 + c.endpoint1);
  const double len = (c.endpoint1 - c.endpoint0).norm();
  const int samples = std::max(2, static_cast<int>(len / 0.05));
  switch (c.status) {
    case JoinStatus::kTooSteep: {
      const int steep = a.inclination_rad >= b.inclination_rad ? c.plane_a : c.plane_b;
      return "too steep: " + planeName(map, steep) +
             fmt(" rises %.1f deg, more than the robot the map was compiled for climbs",
                 map.planes[static_cast<std::size_t>(steep)].inclination_rad * 180.0 / M_PI);
    }
    case JoinStatus::kBlocked: {
      int blocked = 0;
      bool first = true;
      for (int i = 0; i <= samples; ++i) {
        const Vec3 x = c.endpoint0 + (c.endpoint1 - c.endpoint0) * (static_cast<double>(i) / samples);
        double ea, eb;
        CellState sa, sb;
        const bool in_a = cellAt(a, x, &ea, &sa), in_b = cellAt(b, x, &eb, &sb);
        if ((in_a && sa == CellState::kOccupied) || (in_b && sb == CellState::kOccupied)) {
          ++blocked;
          if (first) *where = x, first = false;
        }
      }
      return fmt("line blocked: obstacles on %.2f m of its %.2f m, the first at ", blocked * len / samples, len) + at(*where);
    }
    case JoinStatus::kTooNarrow: {
      double widest = -std::numeric_limits<double>::infinity();
      for (int i = 0; i <= samples; ++i) {
        const Vec3 x = c.endpoint0 + (c.endpoint1 - c.endpoint0) * (static_cast<double>(i) / samples);
        double ea = -1e9, eb = -1e9;
        CellState sa, sb;
        cellAt(a, x, &ea, &sa);
        cellAt(b, x, &eb, &sb);
        if (std::min(ea, eb) > widest) widest = std::min(ea, eb), *where = x;
      }
      return fmt("robot does not fit: the widest clearance along the line is %.2f m, the robot keeps %.2f m", widest,
                 config.safety_distance_m);
    }
    case JoinStatus::kPlanesPart:
      return "planes part: nowhere on the line do the two planes come within the switch gap of each other";
    case JoinStatus::kJoined:
      break;
  }
  return "not joined (the map predates format 1.1 and records no reason)";
}

/// The Safe and Interline cell centres of a plane in world coordinates, every `stride`-th.
Vec3List safeCells(const Plane& p, int stride) {
  Vec3List out;
  for (int r = 0; r < p.grid.rows; r += stride) {
    for (int c = 0; c < p.grid.cols; c += stride) {
      const CellState s = p.grid.state(r, c);
      if (s != CellState::kSafe && s != CellState::kInterline) continue;
      const Vec2 xy = p.grid.cellCenter(r, c);
      out.push_back(p.world_from_plane * Vec3(xy.x(), xy.y(), 0.0));
    }
  }
  return out;
}

/// Where two planes' Safe cells come closest, if within `touch`: the two points.
bool closest(const Vec3List& a, const Vec3List& b, double touch, Vec3* pa, Vec3* pb) {
  if (a.empty() || b.empty()) return false;
  auto key = [&](const Vec3& x) {
    const long ix = static_cast<long>(std::floor(x.x() / touch)), iy = static_cast<long>(std::floor(x.y() / touch)),
               iz = static_cast<long>(std::floor(x.z() / touch));
    return (ix * 73856093L) ^ (iy * 19349663L) ^ (iz * 83492791L);
  };
  std::unordered_map<long, std::vector<int>> grid;
  for (std::size_t i = 0; i < b.size(); ++i) grid[key(b[i])].push_back(static_cast<int>(i));
  double best = touch * touch;
  bool found = false;
  for (const Vec3& x : a) {
    for (int d = 0; d < 27; ++d) {
      const Vec3 y = x + touch * Vec3(d % 3 - 1, (d / 3) % 3 - 1, d / 9 - 1);
      const auto it = grid.find(key(y));
      if (it == grid.end()) continue;
      for (int j : it->second) {
        const double d2 = (b[static_cast<std::size_t>(j)] - x).squaredNorm();
        if (d2 <= best) best = d2, *pa = x, *pb = b[static_cast<std::size_t>(j)], found = true;
      }
    }
  }
  return found;
}

}  // namespace

bool locatePlane(const Map& map, const Vec3& world, double above_m, double below_m, PlaneLocation* out) {
  if (!world.allFinite()) return false;
  int best = -1;
  double best_score = 1e300;
  PlaneLocation found;
  for (std::size_t i = 0; i < map.planes.size(); ++i) {
    const Plane& p = map.planes[i];
    const Vec3 q = p.world_from_plane.inverse() * world;
    if (q.z() > above_m || q.z() < -below_m) continue;
    if (!pointInPolygon(p.polygon, q.head<2>())) continue;
    int r, c;
    if (!p.grid.cellOf(q.head<2>(), &r, &c)) continue;
    // Prefer the plane just below; a plane slightly above counts as farther.
    const double score = q.z() >= 0.0 ? q.z() : 2.0 * -q.z();
    if (score >= best_score) continue;
    best_score = score;
    best = static_cast<int>(i);
    found.plane = best;
    found.plane_xy = q.head<2>();
    found.world = p.world_from_plane * Vec3(q.x(), q.y(), 0.0);
    found.height_m = q.z();
  }
  if (best < 0) return false;
  *out = found;
  return true;
}

std::set<int> reachablePlanes(const Map& map, int from) {
  std::vector<bool> seen(map.vertices.size(), false);
  std::vector<int> stack;
  for (std::size_t v = 0; v < map.vertices.size(); ++v) {
    const Connection& c = map.connections[static_cast<std::size_t>(map.vertices[v].connection)];
    if (c.plane_a == from || c.plane_b == from) seen[v] = true, stack.push_back(static_cast<int>(v));
  }
  std::vector<std::vector<int>> adjacent(map.vertices.size());
  for (const GraphEdge& e : map.edges) {
    adjacent[static_cast<std::size_t>(e.vertex_a)].push_back(e.vertex_b);
    adjacent[static_cast<std::size_t>(e.vertex_b)].push_back(e.vertex_a);
  }
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : adjacent[static_cast<std::size_t>(v)]) {
      if (!seen[static_cast<std::size_t>(w)]) seen[static_cast<std::size_t>(w)] = true, stack.push_back(w);
    }
  }
  std::set<int> planes{from};
  for (std::size_t v = 0; v < map.vertices.size(); ++v) {
    if (!seen[v]) continue;
    const Connection& c = map.connections[static_cast<std::size_t>(map.vertices[v].connection)];
    planes.insert(c.plane_a);
    planes.insert(c.plane_b);
  }
  return planes;
}

RouteExplanation explainRoute(const Map& map, int start_plane, int goal_plane, const ExplainConfig& config) {
  RouteExplanation out;
  out.start_side = reachablePlanes(map, start_plane);
  out.goal_side = reachablePlanes(map, goal_plane);
  if (out.start_side.count(goal_plane)) {
    out.joined = true;
    out.summary = planeName(map, start_plane) + " and " + planeName(map, goal_plane) + " are joined through the plane graph";
    return out;
  }
  std::vector<bool> has_vertex(map.connections.size(), false);
  for (const GraphVertex& v : map.vertices) has_vertex[static_cast<std::size_t>(v.connection)] = true;
  auto collect = [&](auto other_side) {
    std::vector<Disconnection> found;
    std::set<std::pair<int, int>> with_line;
    for (std::size_t ci = 0; ci < map.connections.size(); ++ci) {
      const Connection& c = map.connections[ci];
      int a = c.plane_a, b = c.plane_b;
      if (!out.start_side.count(a)) std::swap(a, b);
      if (!out.start_side.count(a) || out.start_side.count(b) || !other_side(b)) continue;
      with_line.insert({a, b});
      Disconnection d{a, b, static_cast<int>(ci), "", Vec3::Zero(), 0.0};
      if (has_vertex[ci]) {
        d.where = 0.5 * (c.endpoint0 + c.endpoint1);
        d.reason = "joined at a vertex, but no in-plane path keeps the clearance from the rest of " + planeName(map, a) +
                   " to it";
      } else {
        d.reason = lineReason(map, c, config, &d.where);
      }
      found.push_back(d);
    }
    // Touching planes with no line between them: a step, or a gap.
    std::vector<Vec3List> cells(map.planes.size());
    auto cellsOf = [&](int p) -> const Vec3List& {
      if (cells[static_cast<std::size_t>(p)].empty()) cells[static_cast<std::size_t>(p)] = safeCells(map.planes[static_cast<std::size_t>(p)], 2);
      return cells[static_cast<std::size_t>(p)];
    };
    for (int a : out.start_side) {
      for (int b = 0; b < static_cast<int>(map.planes.size()); ++b) {
        if (out.start_side.count(b) || !other_side(b) || with_line.count({a, b})) continue;
        Vec3 pa, pb;
        if (!closest(cellsOf(a), cellsOf(b), config.touch_m, &pa, &pb)) continue;
        const Vec3 up = map.meta.up;
        const double dz = std::abs(up.dot(pb - pa)), dh = ((pb - pa) - up.dot(pb - pa) * up).norm();
        Disconnection d{a, b, -1, "", 0.5 * (pa + pb), (pb - pa).norm()};
        d.reason = dz > config.step_m ? fmt("step too high: %.2f m between them, %.2f m apart across", dz, dh)
                                      : fmt("gap too wide: %.2f m between them, no connection line", dh);
        found.push_back(d);
      }
    }
    std::sort(found.begin(), found.end(), [](const Disconnection& x, const Disconnection& y) {
      if ((x.connection >= 0) != (y.connection >= 0)) return x.connection >= 0;  // a line first
      return x.gap_m < y.gap_m;
    });
    return found;
  };
  out.pairs = collect([&](int b) { return out.goal_side.count(b) > 0; });
  std::string lead = planeName(map, start_plane) + " does not reach " + planeName(map, goal_plane);
  if (out.pairs.empty()) {
    out.pairs = collect([](int) { return true; });
    lead += "; the two sides do not touch";
    if (out.pairs.empty()) {
      out.summary = lead + ", and nothing touches the start's side";
      return out;
    }
    out.summary = lead + "; nearest on the start's side: ";
  } else {
    out.summary = lead + "; nearest pair that touches but is not joined: ";
  }
  const Disconnection& d = out.pairs.front();
  out.summary += planeName(map, d.plane_a) + " and " + planeName(map, d.plane_b) + " at " + at(d.where) + ": " + d.reason;
  return out;
}

}  // namespace planemap
