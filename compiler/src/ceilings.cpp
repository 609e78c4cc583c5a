// A ceiling seen from below looks like a floor. What tells them apart is which side things
// touch it from inside its footprint: walls and furniture stand on a floor, starting flush with
// its surface, and partitions end at a ceiling, flush with it from below; a slab's other face
// lies a thickness away, beyond the contact band, and its edge faces (or a platform's sides)
// touch only its rim. A level plane touched from below and not from above in its interior is
// a ceiling (dropCeilingsByContact, after the merge).
//
// A single-sided scan of a room sees its ceiling from below: a level, large, traversable-looking
// plane. It is told from a real upper floor by three things together: nothing leads to it (no
// connection), a traversable plane lies under most of it, and nothing stands on it. A "stair"
// connected to nothing is dropped too: a flight leads somewhere (where walls meet a ceiling,
// clutter can look like one). Unconnected level pieces at a dropped ceiling's height, with
// nothing on them, are pieces of that ceiling.
#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler {
namespace {

/// No obstacle point stands on the plane: none from 0.1 m up to the robot's height over it.
bool nothingStandsOn(const PlaneGeometry& P, const ObstaclePoints& obstacles, const RobotConfig& robot) {
  const Isometry3 inv = P.world_from_plane.inverse();
  std::unordered_set<std::int64_t> cells;
  for (const Vec2& p : P.points2d) cells.insert(detail::cellKey(detail::cellIndex(p.x(), 0.2), detail::cellIndex(p.y(), 0.2), 0));
  std::size_t standing = 0;
  for (const PointList* list : {&obstacles.loose, &obstacles.edges}) {
    for (const Point3f& o : *list) {
      const Vec3 q = inv * o.cast<double>();
      if (q.z() < 0.1 || q.z() > robot.height_m) continue;
      standing += cells.count(detail::cellKey(detail::cellIndex(q.x(), 0.2), detail::cellIndex(q.y(), 0.2), 0)) ? 1 : 0;
    }
  }
  return standing < 10;
}

/// The plane's footprint on 0.2 m cells, less a rim two cells wide (cells whose 5 x 5
/// neighbourhood is all in it; noise spreads an edge face over the outermost cell or two):
/// what touches the rim is the plane's own edge (a slab's edge face, a platform's sides), what
/// touches the interior stands on it or hangs over it (walls, partitions, furniture).
std::unordered_set<std::int64_t> interiorCells(const AnalysedCloud& cloud, const PlaneCandidate& p, const Isometry3& inv) {
  std::unordered_set<std::int64_t> all, interior;
  for (int i : p.indices) {
    const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
    all.insert(detail::cellKey(detail::cellIndex(q.x(), 0.2), detail::cellIndex(q.y(), 0.2), 0));
  }
  for (std::int64_t key : all) {
    int x, y, z;
    detail::cellCoords(key, &x, &y, &z);
    bool inside = true;
    for (int d = 0; d < 25 && inside; ++d) inside = all.count(detail::cellKey(x + d % 5 - 2, y + d / 5 - 2, 0)) > 0;
    if (inside) interior.insert(key);
  }
  return interior;
}

}  // namespace

int dropCeilingsByContact(const AnalysedCloud& cloud, const CeilingConfig& config, ClassifiedPlanes* planes,
                          std::vector<double>* heights) {
  // What touches a plane: the points of vertical planes (walls, partitions, the sides of
  // furniture). Loose clutter does not count: near a surface it is mostly that surface's own
  // noise.
  std::vector<int> obstacle;
  for (const PlaneCandidate& v : planes->vertical) obstacle.insert(obstacle.end(), v.indices.begin(), v.indices.end());
  std::vector<PlaneCandidate>& tp = planes->traversable;
  std::vector<PlaneCandidate> kept;
  int dropped = 0;
  for (PlaneCandidate& p : tp) {
    if (p.kind != PlaneKind::kFloor) {
      kept.push_back(std::move(p));
      continue;
    }
    const Isometry3 inv = makePlaneFrame(p.normal, Vec3::UnitX(), p.centroid).inverse();
    const std::unordered_set<std::int64_t> cells = interiorCells(cloud, p, inv);
    std::size_t above = 0, below = 0;
    for (int i : obstacle) {
      const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
      const double h = std::abs(q.z());
      if (h < config.contact_min_m || h > config.contact_max_m) continue;
      if (!cells.count(detail::cellKey(detail::cellIndex(q.x(), 0.2), detail::cellIndex(q.y(), 0.2), 0))) continue;
      (q.z() > 0.0 ? above : below) += 1;
    }
    if (below >= static_cast<std::size_t>(config.min_contact_points) && below >= config.below_ratio * above) {
      planes->clutter.insert(planes->clutter.end(), p.indices.begin(), p.indices.end());
      if (heights) heights->push_back(p.centroid.z());
      ++dropped;
    } else {
      kept.push_back(std::move(p));
    }
  }
  tp.swap(kept);
  std::sort(planes->clutter.begin(), planes->clutter.end());
  return dropped;
}

int dropCeilings(std::vector<PlaneGeometry>* planes, std::vector<Connection>* connections, const ObstaclePoints& obstacles,
                 const RobotConfig& robot, const std::vector<double>& ceiling_heights) {
  const std::size_t n = planes->size();
  std::vector<bool> connected(n, false);
  for (const Connection& c : *connections) {
    connected[static_cast<std::size_t>(c.plane_a)] = connected[static_cast<std::size_t>(c.plane_b)] = true;
  }
  std::vector<bool> drop(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const PlaneGeometry& P = (*planes)[i];
    if (connected[i]) continue;
    if (P.kind == PlaneKind::kStair) {  // a flight leads from one plane to another, or it is not one
      drop[i] = true;
      continue;
    }
    if (P.kind != PlaneKind::kFloor || P.points2d.empty()) continue;
    const double z = P.world_from_plane.translation().z();
    // A plane below covering most of it.
    bool covered = false;
    for (std::size_t j = 0; j < n && !covered; ++j) {
      const PlaneGeometry& Q = (*planes)[j];
      if (j == i || Q.kind != PlaneKind::kFloor) continue;
      const double dz = z - Q.world_from_plane.translation().z();
      if (dz < 1.5 || dz > 6.0) continue;
      const Isometry3 to_q = Q.world_from_plane.inverse() * P.world_from_plane;
      std::size_t inside = 0, total = 0;
      for (std::size_t k = 0; k < P.points2d.size(); k += 17) {
        ++total;
        inside += pointInPolygon(Q.polygon, (to_q * Vec3(P.points2d[k].x(), P.points2d[k].y(), 0.0)).head<2>()) ? 1 : 0;
      }
      covered = total > 0 && inside * 2 >= total;
    }
    if (covered && nothingStandsOn(P, obstacles, robot)) drop[i] = true;
  }
  // Pieces of the same ceiling (split by lamps or beams, or over floor the scan did not see):
  // unconnected level planes at a dropped ceiling's height with nothing standing on them.
  for (std::size_t i = 0; i < n; ++i) {
    const PlaneGeometry& P = (*planes)[i];
    if (connected[i] || drop[i] || P.kind != PlaneKind::kFloor || P.points2d.empty()) continue;
    const double z = P.world_from_plane.translation().z();
    bool level_with_ceiling = std::any_of(ceiling_heights.begin(), ceiling_heights.end(),
                                          [&](double h) { return std::abs(h - z) < 0.08; });
    for (std::size_t j = 0; j < n && !level_with_ceiling; ++j) {
      const PlaneGeometry& C = (*planes)[j];
      level_with_ceiling = j != i && drop[j] && C.kind == PlaneKind::kFloor &&
                           std::abs(C.world_from_plane.translation().z() - P.world_from_plane.translation().z()) < 0.15;
    }
    if (level_with_ceiling && nothingStandsOn(P, obstacles, robot)) drop[i] = true;
  }
  std::vector<int> remap(n, -1);
  std::vector<PlaneGeometry> kept;
  for (std::size_t i = 0; i < n; ++i) {
    if (drop[i]) continue;
    remap[i] = static_cast<int>(kept.size());
    kept.push_back(std::move((*planes)[i]));
  }
  const int dropped = static_cast<int>(n - kept.size());
  planes->swap(kept);
  for (Connection& c : *connections) {
    c.plane_a = remap[static_cast<std::size_t>(c.plane_a)];
    c.plane_b = remap[static_cast<std::size_t>(c.plane_b)];
  }
  return dropped;
}

}  // namespace planemap::compiler
