#include "planemap/common/map_diff.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "planemap/common/map_explain.hpp"

namespace planemap {
namespace {

constexpr double kDeg = M_PI / 180.0;
/// At most this many Safe cells of a plane are tried against the other plane's grid.
constexpr std::size_t kMaxOverlapSamples = 4000;

double safeArea(const Plane& p) {
  const auto n = std::count(p.grid.states.begin(), p.grid.states.end(), static_cast<std::uint8_t>(CellState::kSafe));
  return static_cast<double>(n) * p.grid.resolution_m * p.grid.resolution_m;
}

/// The plane's centre along the map's up (a tilted scan's map keeps the cloud's frame) [m].
double heightAlongUp(const Map& map, const Plane& p) { return map.meta.up.normalized().dot(p.world_from_plane.translation()); }

double angleDeg(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) / kDeg; }

/// The fraction of a's Safe cells (up to kMaxOverlapSamples of them, evenly spread) whose
/// centres fall on Safe cells of b.
double overlap(const Plane& a, const Plane& b) {
  std::vector<std::size_t> safe;
  for (std::size_t i = 0; i < a.grid.states.size(); ++i) {
    if (a.grid.states[i] == static_cast<std::uint8_t>(CellState::kSafe)) safe.push_back(i);
  }
  if (safe.empty()) return 0.0;
  const std::size_t stride = std::max<std::size_t>(1, safe.size() / kMaxOverlapSamples);
  const Isometry3 b_from_a = b.world_from_plane.inverse() * a.world_from_plane;
  std::size_t tried = 0, hit = 0;
  for (std::size_t k = 0; k < safe.size(); k += stride) {
    const int r = static_cast<int>(safe[k] / static_cast<std::size_t>(a.grid.cols));
    const int c = static_cast<int>(safe[k] % static_cast<std::size_t>(a.grid.cols));
    const Vec2 x = a.grid.cellCenter(r, c);
    const Vec3 q = b_from_a * Vec3(x.x(), x.y(), 0.0);
    int rb, cb;
    ++tried;
    if (b.grid.cellOf(q.head<2>(), &rb, &cb) && b.grid.state(rb, cb) == CellState::kSafe) ++hit;
  }
  return static_cast<double>(hit) / static_cast<double>(tried);
}

/// old plane -> new plane (-1: none), one to one, best overlap first.
std::vector<int> matchPlanes(const Map& a, const Map& b, const std::vector<double>& area_a, const std::vector<double>& area_b,
                             const DiffConfig& config) {
  struct Candidate {
    double score;
    int i, j;
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < a.planes.size(); ++i) {
    const Plane& pa = a.planes[i];
    for (std::size_t j = 0; j < b.planes.size(); ++j) {
      const Plane& pb = b.planes[j];
      if (pa.kind != pb.kind || angleDeg(pa.normal(), pb.normal()) > config.max_normal_deg) continue;
      const double off_ab = std::abs(pa.normal().dot(pb.world_from_plane.translation()) - pa.offset());
      const double off_ba = std::abs(pb.normal().dot(pa.world_from_plane.translation()) - pb.offset());
      if (std::max(off_ab, off_ba) > config.max_offset_m) continue;
      // The smaller plane's cells on the larger one's.
      const bool a_smaller = area_a[i] <= area_b[j];
      const double o = a_smaller ? overlap(pa, pb) : overlap(pb, pa);
      if (o >= config.min_overlap) candidates.push_back({o, static_cast<int>(i), static_cast<int>(j)});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.score > y.score || (x.score == y.score && (x.i < y.i || (x.i == y.i && x.j < y.j)));
  });
  std::vector<int> match(a.planes.size(), -1);
  std::vector<bool> taken(b.planes.size(), false);
  for (const Candidate& c : candidates) {
    if (match[static_cast<std::size_t>(c.i)] >= 0 || taken[static_cast<std::size_t>(c.j)]) continue;
    match[static_cast<std::size_t>(c.i)] = c.j;
    taken[static_cast<std::size_t>(c.j)] = true;
  }
  return match;
}

PlaneChange planeChange(const Map& a, const std::vector<double>& area_a, int i, const Map& b, const std::vector<double>& area_b, int j) {
  PlaneChange c;
  c.old_plane = i;
  c.new_plane = j;
  const Plane& ref = i >= 0 ? a.planes[static_cast<std::size_t>(i)] : b.planes[static_cast<std::size_t>(j)];
  c.kind = ref.kind;
  c.height_m = heightAlongUp(i >= 0 ? a : b, ref);
  if (i >= 0) c.old_area_m2 = area_a[static_cast<std::size_t>(i)];
  if (j >= 0) c.new_area_m2 = area_b[static_cast<std::size_t>(j)];
  if (i >= 0 && j >= 0) c.normal_change_deg = angleDeg(a.planes[static_cast<std::size_t>(i)].normal(), b.planes[static_cast<std::size_t>(j)].normal());
  return c;
}

std::string planeText(const PlaneChange& c, bool old_side) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s plane %d (%s, %.1f m^2 Safe, at %.2f m)", old_side ? "old" : "new",
                old_side ? c.old_plane : c.new_plane, toString(c.kind), old_side ? c.old_area_m2 : c.new_area_m2, c.height_m);
  return buf;
}

}  // namespace

int MapDiff::reach_lost() const {
  return static_cast<int>(std::count_if(storeys.begin(), storeys.end(), [](const StoreyReach& s) { return s.old_joined && !s.new_joined; }));
}
int MapDiff::reach_gained() const {
  return static_cast<int>(std::count_if(storeys.begin(), storeys.end(), [](const StoreyReach& s) { return !s.old_joined && s.new_joined; }));
}
bool MapDiff::any_change() const {
  return !planes_removed.empty() || !planes_added.empty() || !planes_changed.empty() || !connections_removed.empty() ||
         !connections_added.empty() || !connections_changed.empty() || reach_lost() > 0 || reach_gained() > 0;
}

MapDiff diffMaps(const Map& old_map, const Map& new_map, const DiffConfig& config) {
  MapDiff d;
  std::vector<double> old_area, new_area;
  for (const Plane& p : old_map.planes) old_area.push_back(safeArea(p));
  for (const Plane& p : new_map.planes) new_area.push_back(safeArea(p));
  const std::vector<int> match = matchPlanes(old_map, new_map, old_area, new_area, config);
  std::vector<bool> matched_new(new_map.planes.size(), false);
  for (std::size_t i = 0; i < old_map.planes.size(); ++i) {
    const int j = match[i];
    if (j < 0) {
      d.planes_removed.push_back(planeChange(old_map, old_area, static_cast<int>(i), new_map, new_area, -1));
      continue;
    }
    matched_new[static_cast<std::size_t>(j)] = true;
    const PlaneChange c = planeChange(old_map, old_area, static_cast<int>(i), new_map, new_area, j);
    const double area_change = std::abs(c.new_area_m2 - c.old_area_m2) / std::max(1e-9, c.old_area_m2);
    if (area_change > config.changed_area || c.normal_change_deg > config.changed_normal_deg) {
      d.planes_changed.push_back(c);
    } else {
      ++d.planes_same;
    }
  }
  for (std::size_t j = 0; j < new_map.planes.size(); ++j) {
    if (!matched_new[j]) d.planes_added.push_back(planeChange(old_map, old_area, -1, new_map, new_area, static_cast<int>(j)));
  }

  // Connections: the same pair of planes (matched), the nearest line of that pair.
  std::vector<bool> used_new(new_map.connections.size(), false);
  auto middle = [](const Connection& c) { return Vec3(0.5 * (c.endpoint0 + c.endpoint1)); };
  for (std::size_t k = 0; k < old_map.connections.size(); ++k) {
    const Connection& oc = old_map.connections[k];
    ConnectionChange cc;
    cc.old_connection = static_cast<int>(k);
    cc.old_a = oc.plane_a, cc.old_b = oc.plane_b, cc.old_status = oc.status;
    const int a = match[static_cast<std::size_t>(oc.plane_a)], b = match[static_cast<std::size_t>(oc.plane_b)];
    int best = -1;
    double best_d = 1e300;
    for (std::size_t m = 0; m < new_map.connections.size() && a >= 0 && b >= 0; ++m) {
      const Connection& nc = new_map.connections[m];
      if (used_new[m] || !((nc.plane_a == a && nc.plane_b == b) || (nc.plane_a == b && nc.plane_b == a))) continue;
      const double dist = (middle(nc) - middle(oc)).norm();
      if (dist < best_d) best = static_cast<int>(m), best_d = dist;
    }
    if (best < 0) {
      d.connections_removed.push_back(cc);
      continue;
    }
    used_new[static_cast<std::size_t>(best)] = true;
    const Connection& nc = new_map.connections[static_cast<std::size_t>(best)];
    cc.new_connection = best;
    cc.new_a = nc.plane_a, cc.new_b = nc.plane_b, cc.new_status = nc.status;
    if (cc.new_status != cc.old_status) {
      d.connections_changed.push_back(cc);
    } else {
      ++d.connections_same;
    }
  }
  for (std::size_t m = 0; m < new_map.connections.size(); ++m) {
    if (used_new[m]) continue;
    ConnectionChange cc;
    cc.new_connection = static_cast<int>(m);
    cc.new_a = new_map.connections[m].plane_a, cc.new_b = new_map.connections[m].plane_b;
    cc.new_status = new_map.connections[m].status;
    d.connections_added.push_back(cc);
  }

  // Storeys: the old map's large floors, lowest first, and which reach which in each map.
  const std::vector<Storey> storeys = mapStoreys(old_map, config.storey_min_area_m2);
  for (std::size_t s = 0; s < storeys.size(); ++s) {
    const int a = storeys[s].plane;
    const std::set<int> old_reach = reachablePlanes(old_map, a);
    const int na = match[static_cast<std::size_t>(a)];
    const std::set<int> new_reach = na >= 0 ? reachablePlanes(new_map, na) : std::set<int>{};
    for (std::size_t t = s + 1; t < storeys.size(); ++t) {
      StoreyReach r;
      r.old_a = a, r.old_b = storeys[t].plane;
      r.new_a = na, r.new_b = match[static_cast<std::size_t>(r.old_b)];
      r.height_a_m = storeys[s].height_m;
      r.height_b_m = storeys[t].height_m;
      r.old_joined = old_reach.count(r.old_b) > 0;
      r.new_joined = r.new_a >= 0 && r.new_b >= 0 && new_reach.count(r.new_b) > 0;
      d.storeys.push_back(r);
    }
  }
  return d;
}

std::vector<Storey> mapStoreys(const Map& map, double min_area_m2) {
  std::vector<Storey> storeys;
  for (std::size_t i = 0; i < map.planes.size(); ++i) {
    const Plane& p = map.planes[i];
    if (p.kind != PlaneKind::kFloor) continue;
    const double area = safeArea(p);
    if (area >= min_area_m2) storeys.push_back({static_cast<int>(i), heightAlongUp(map, p), area});
  }
  std::sort(storeys.begin(), storeys.end(), [](const Storey& x, const Storey& y) {
    return x.height_m < y.height_m || (x.height_m == y.height_m && x.plane < y.plane);
  });
  return storeys;
}

std::string diffText(const MapDiff& d) {
  std::ostringstream out;
  char buf[256];
  for (const StoreyReach& r : d.storeys) {
    if (r.old_joined == r.new_joined) continue;
    std::snprintf(buf, sizeof buf, "reachability %s: the storey at %.2f m (old plane %d) %s the storey at %.2f m (old plane %d)%s\n",
                  r.old_joined ? "lost" : "gained", r.height_a_m, r.old_a, r.old_joined ? "no longer reaches" : "now reaches",
                  r.height_b_m, r.old_b,
                  r.new_a < 0 || r.new_b < 0 ? " (a storey is missing from the new map)" : "");
    out << buf;
  }
  for (const PlaneChange& c : d.planes_removed) out << "plane removed: " << planeText(c, true) << "\n";
  for (const PlaneChange& c : d.planes_added) out << "plane added: " << planeText(c, false) << "\n";
  for (const PlaneChange& c : d.planes_changed) {
    std::snprintf(buf, sizeof buf, "plane changed: old plane %d -> new plane %d (%s at %.2f m): Safe %.1f -> %.1f m^2, normal turned %.1f deg\n",
                  c.old_plane, c.new_plane, toString(c.kind), c.height_m, c.old_area_m2, c.new_area_m2, c.normal_change_deg);
    out << buf;
  }
  for (const ConnectionChange& c : d.connections_removed) {
    std::snprintf(buf, sizeof buf, "connection removed: old %d (planes %d-%d, %s)\n", c.old_connection, c.old_a, c.old_b, toString(c.old_status));
    out << buf;
  }
  for (const ConnectionChange& c : d.connections_added) {
    std::snprintf(buf, sizeof buf, "connection added: new %d (planes %d-%d, %s)\n", c.new_connection, c.new_a, c.new_b, toString(c.new_status));
    out << buf;
  }
  for (const ConnectionChange& c : d.connections_changed) {
    std::snprintf(buf, sizeof buf, "connection changed: old %d (planes %d-%d) %s -> new %d (planes %d-%d) %s\n", c.old_connection, c.old_a,
                  c.old_b, toString(c.old_status), c.new_connection, c.new_a, c.new_b, toString(c.new_status));
    out << buf;
  }
  std::snprintf(buf, sizeof buf,
                "planes: %d same, %zu changed, %zu added, %zu removed; connections: %d same, %zu changed, %zu added, %zu removed; "
                "storey pairs: %zu, %d lost, %d gained\n",
                d.planes_same, d.planes_changed.size(), d.planes_added.size(), d.planes_removed.size(), d.connections_same,
                d.connections_changed.size(), d.connections_added.size(), d.connections_removed.size(), d.storeys.size(),
                d.reach_lost(), d.reach_gained());
  out << buf;
  return out.str();
}

}  // namespace planemap
