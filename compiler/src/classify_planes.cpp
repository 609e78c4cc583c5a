// Stage 3 (Merge, Sec. III): plane fits, classification by inclination, stair flights merged
// into one inclined plane, coplanar adjacent planes merged, slab undersides dropped.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <unordered_map>
#include <unordered_set>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler {
namespace {

using detail::cellIndex;
using detail::cellKey;

constexpr double kDeg = M_PI / 180.0;
constexpr double kAreaCellM = 0.1;

PlaneKind kindOf(double inclination_rad, const ClassifyConfig& c) {
  return inclination_rad <= c.floor_max_deg * kDeg ? PlaneKind::kFloor : PlaneKind::kRamp;
}

/// Labels per point: index into `planes`, or -1.
std::vector<int> labelPoints(std::size_t n, const std::vector<PlaneCandidate>& planes) {
  std::vector<int> labels(n, -1);
  for (std::size_t k = 0; k < planes.size(); ++k) {
    for (int i : planes[k].indices) labels[static_cast<std::size_t>(i)] = static_cast<int>(k);
  }
  return labels;
}

/// Extent of the points' xy projection along their minor horizontal axis [m].
double minorHorizontalExtent(const AnalysedCloud& cloud, const std::vector<int>& idx) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i : idx) mean += cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>();
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int i : idx) {
    const Eigen::Vector2d d = cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d minor = eig.eigenvectors().col(0);
  double lo = 1e300, hi = -1e300;
  for (int i : idx) {
    const double s = minor.dot(cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>());
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return hi - lo;
}

/// Width of a plane: the 5th to 95th percentile spread of its points along their minor
/// in-plane axis [m].
double planeWidth(const AnalysedCloud& cloud, const PlaneCandidate& p) {
  const Isometry3 inv = makePlaneFrame(p.normal, Vec3::UnitX(), p.centroid).inverse();
  std::vector<Eigen::Vector2d> q;
  q.reserve(p.indices.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int i : p.indices) {
    q.push_back((inv * cloud.points[static_cast<std::size_t>(i)].cast<double>()).head<2>());
    cov += q.back() * q.back().transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d minor = eig.eigenvectors().col(0);
  std::vector<double> s;
  s.reserve(q.size());
  for (const auto& v : q) s.push_back(minor.dot(v));
  std::sort(s.begin(), s.end());
  return s[s.size() * 95 / 100] - s[s.size() * 5 / 100];
}

/// Moves clutter points that lie on a traversable plane into it: points within the plane's
/// footprint grown by `reach_cells` cells and within `tolerance` of the plane, each to the
/// nearest such plane.
void absorbClutter(const AnalysedCloud& cloud, double floor_tol_m, double stair_tol_m, int reach_cells,
                   int stair_reach_cells, ClassifiedPlanes* planes) {
  if (planes->clutter.empty() || planes->traversable.empty()) return;
  struct Footprint {
    Isometry3 inv;
    std::unordered_set<std::int64_t> cells;
    double tol;
  };
  std::vector<Footprint> prints;
  for (const PlaneCandidate& p : planes->traversable) {
    Footprint f{makePlaneFrame(p.normal, Vec3::UnitX(), p.centroid).inverse(), {},
                p.kind == PlaneKind::kStair ? stair_tol_m : floor_tol_m};
    const int reach = p.kind == PlaneKind::kStair ? stair_reach_cells : reach_cells;
    for (int i : p.indices) {
      const Vec3 q = f.inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
      const int cx = cellIndex(q.x(), kAreaCellM), cy = cellIndex(q.y(), kAreaCellM);
      for (int dx = -reach; dx <= reach; ++dx) {
        for (int dy = -reach; dy <= reach; ++dy) f.cells.insert(cellKey(cx + dx, cy + dy, 0));
      }
    }
    prints.push_back(std::move(f));
  }
  std::vector<int> rest;
  for (int i : planes->clutter) {
    const Vec3 x = cloud.points[static_cast<std::size_t>(i)].cast<double>();
    int best = -1;
    double best_h = 1e300;
    for (std::size_t k = 0; k < prints.size(); ++k) {
      const Vec3 q = prints[k].inv * x;
      const double h = std::abs(q.z());
      if (h > prints[k].tol || h >= best_h) continue;
      if (!prints[k].cells.count(cellKey(cellIndex(q.x(), kAreaCellM), cellIndex(q.y(), kAreaCellM), 0))) continue;
      best = static_cast<int>(k);
      best_h = h;
    }
    if (best < 0) rest.push_back(i);
    else planes->traversable[static_cast<std::size_t>(best)].indices.push_back(i);
  }
  for (PlaneCandidate& p : planes->traversable) std::sort(p.indices.begin(), p.indices.end());
  planes->clutter.swap(rest);
}

/// True if some point of b lies within about 0.1 m of a point of a.
bool touches(const AnalysedCloud& cloud, const std::vector<int>& a, const std::vector<int>& b) {
  const double rc = 0.1;
  std::unordered_set<std::int64_t> near;
  for (int i : a) {
    const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
    near.insert(cellKey(cellIndex(q.x(), rc), cellIndex(q.y(), rc), cellIndex(q.z(), rc)));
  }
  for (int i : b) {
    const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
    const int cx = cellIndex(q.x(), rc), cy = cellIndex(q.y(), rc), cz = cellIndex(q.z(), rc);
    for (int d = 0; d < 27; ++d) {
      if (near.count(cellKey(cx + d % 3 - 1, cy + (d / 3) % 3 - 1, cz + d / 9 - 1))) return true;
    }
  }
  return false;
}

/// Risers: the points of low vertical segments touching the flight that lie within the
/// flight's band (its lateral and ascent extent, within max_riser_m of its plane) join it.
/// A slab edge the flight arrives at only gives up the part behind the flight.
void absorbRisers(const AnalysedCloud& cloud, const StairConfig& config, PlaneCandidate* stair,
                  std::vector<PlaneCandidate>* vertical, std::vector<bool>* removed) {
  detail::fitPlane(cloud, stair);
  const Vec3 ascent = ascentDirection(stair->normal);
  const Vec3 lateral = stair->normal.cross(ascent);
  double alo = 1e300, ahi = -1e300, llo = 1e300, lhi = -1e300;
  for (int i : stair->indices) {
    const Vec3 d = cloud.points[static_cast<std::size_t>(i)].cast<double>() - stair->centroid;
    alo = std::min(alo, ascent.dot(d)), ahi = std::max(ahi, ascent.dot(d));
    llo = std::min(llo, lateral.dot(d)), lhi = std::max(lhi, lateral.dot(d));
  }
  for (std::size_t v = 0; v < vertical->size(); ++v) {
    if ((*removed)[v]) continue;
    PlaneCandidate& p = (*vertical)[v];
    const double dz = detail::heightSpan(cloud, p.indices);
    if (dz > config.max_riser_m + 0.1) continue;
    if (!touches(cloud, stair->indices, p.indices)) continue;
    std::vector<int> rest;
    for (int i : p.indices) {
      const Vec3 d = cloud.points[static_cast<std::size_t>(i)].cast<double>() - stair->centroid;
      const double a = ascent.dot(d), l = lateral.dot(d), h = stair->normal.dot(d);
      if (a >= alo - 0.1 && a <= ahi + 0.1 && l >= llo - 0.05 && l <= lhi + 0.05 && std::abs(h) <= config.max_riser_m) {
        stair->indices.push_back(i);
      } else {
        rest.push_back(i);
      }
    }
    p.indices.swap(rest);
    if (p.indices.size() < 10) (*removed)[v] = true;
  }
}

/// Keeps the contiguous run of 0.1 m bins along `axis` around the fullest one whose counts
/// reach `fraction` of it.
void trimAlong(const AnalysedCloud& cloud, const Vec3& axis, double fraction, PlaneCandidate* p) {
  const double bin = 0.1;
  std::map<int, int> counts;
  for (int i : p->indices) {
    counts[cellIndex(axis.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - p->centroid), bin)]++;
  }
  if (counts.empty()) return;
  int peak = counts.begin()->first, best = 0;
  for (const auto& [b, c] : counts) {
    if (c > best) best = c, peak = b;
  }
  const int floor_count = std::max(1, static_cast<int>(fraction * best));
  int lo = peak, hi = peak;
  while (counts.count(lo - 1) && counts[lo - 1] >= floor_count) --lo;
  while (counts.count(hi + 1) && counts[hi + 1] >= floor_count) ++hi;
  std::vector<int> kept;
  for (int i : p->indices) {
    const int b = cellIndex(axis.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - p->centroid), bin);
    if (b >= lo && b <= hi) kept.push_back(i);
  }
  p->indices.swap(kept);
}

/// Keeps the flight's own width: drops strips such as the edge of the slab a flight arrives
/// at, which lie close to the flight's plane but run sideways.
void trimLaterally(const AnalysedCloud& cloud, PlaneCandidate* p) {
  detail::fitPlane(cloud, p);
  const Vec3 ascent = ascentDirection(p->normal);
  if (ascent.isZero()) return;
  trimAlong(cloud, p->normal.cross(ascent), 0.3, p);
}

/// The points grouped into 3D-connected parts (points in the same or touching 0.1 m cells),
/// each group in input order; groups ordered by their first point.
std::vector<std::vector<int>> connectedGroups(const AnalysedCloud& cloud, const std::vector<int>& idx) {
  const double cell = 0.1;
  std::unordered_map<std::int64_t, std::vector<int>> cells;  // cell -> slots into idx
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Point3f& q = cloud.points[static_cast<std::size_t>(idx[k])];
    cells[cellKey(cellIndex(q.x(), cell), cellIndex(q.y(), cell), cellIndex(q.z(), cell))].push_back(static_cast<int>(k));
  }
  detail::DisjointSets sets(idx.size());
  for (const auto& [key, slots] : cells) {
    for (std::size_t k = 1; k < slots.size(); ++k) sets.unite(slots[0], slots[k]);
    int x, y, z;
    detail::cellCoords(key, &x, &y, &z);
    for (int d = 0; d < 27; ++d) {
      const auto it = cells.find(cellKey(x + d % 3 - 1, y + (d / 3) % 3 - 1, z + d / 9 - 1));
      if (it != cells.end()) sets.unite(slots[0], it->second[0]);
    }
  }
  std::map<int, std::vector<int>> groups;  // root (its smallest slot) -> members
  for (std::size_t k = 0; k < idx.size(); ++k) groups[sets.find(static_cast<int>(k))].push_back(idx[k]);
  std::vector<std::vector<int>> out;
  for (auto& [root, members] : groups) out.push_back(std::move(members));
  return out;
}

/// Keeps the largest 3D-connected part of the points.
void keepLargestComponent(const AnalysedCloud& cloud, std::vector<int>* idx) {
  if (idx->empty()) return;
  std::vector<std::vector<int>> groups = connectedGroups(cloud, *idx);
  std::size_t best = 0;
  for (std::size_t g = 1; g < groups.size(); ++g) {
    if (groups[g].size() > groups[best].size()) best = g;
  }
  idx->swap(groups[best]);
}

/// Fraction of the flight's bounding rectangle (ascent x lateral) that its points cover.
double fillRatio(const AnalysedCloud& cloud, const PlaneCandidate& p) {
  const Vec3 ascent = ascentDirection(p.normal);
  if (ascent.isZero()) return 0.0;
  const Vec3 lateral = p.normal.cross(ascent);
  double alo = 1e300, ahi = -1e300, llo = 1e300, lhi = -1e300;
  for (int i : p.indices) {
    const Vec3 d = cloud.points[static_cast<std::size_t>(i)].cast<double>() - p.centroid;
    alo = std::min(alo, ascent.dot(d)), ahi = std::max(ahi, ascent.dot(d));
    llo = std::min(llo, lateral.dot(d)), lhi = std::max(lhi, lateral.dot(d));
  }
  const double box = std::max(1e-6, (ahi - alo) * (lhi - llo));
  return detail::projectedArea(cloud, p, kAreaCellM) / box;
}

/// Stair flights whose treads region growing could not separate (normals blend over short
/// risers): connected clutter whose best plane is inclined like a stair and whose points
/// scatter about it like a sawtooth. Returns the flights' points, refitted and trimmed.
std::vector<PlaneCandidate> stairsFromClutter(const AnalysedCloud& cloud, const StairConfig& config,
                                              std::vector<int>* clutter) {
  std::vector<PlaneCandidate> flights;
  if (clutter->size() < 50) return flights;
  const std::vector<std::vector<int>> groups = connectedGroups(cloud, *clutter);
  std::vector<bool> used(cloud.points.size(), false);
  std::mt19937 rng(1);  // fixed seed: the same cloud gives the same map
  const double band = 0.6 * config.max_riser_m;
  auto accept = [&](PlaneCandidate& p) {
    const double dz = detail::heightSpan(cloud, p.indices);
    const double incl = p.inclination_rad / kDeg;
    if (p.indices.size() < 100 || incl < 15.0 || incl > 50.0) return false;
    if (dz < config.min_treads * config.min_riser_m + config.min_riser_m) return false;
    if (p.rms_m < 0.01 || p.rms_m > 0.5 * config.max_riser_m) return false;
    if (detail::projectedArea(cloud, p, kAreaCellM) < config.min_flight_area_m2) return false;
    if (fillRatio(cloud, p) < config.min_fill_ratio) return false;
    p.kind = PlaneKind::kStair;
    for (int i : p.indices) used[static_cast<std::size_t>(i)] = true;
    flights.push_back(p);
    return true;
  };
  for (const std::vector<int>& group : groups) {
    if (group.size() < 100) continue;
    {  // A group holding one flight: fit, trim what is far off (posts, rails), refit.
      PlaneCandidate p;
      p.indices = group;
      for (int pass = 0; pass < 2 && p.indices.size() >= 100; ++pass) {
        detail::fitPlane(cloud, &p);
        std::vector<int> near;
        for (int i : p.indices) {
          if (std::abs(p.normal.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>()) - p.offset()) <= config.max_riser_m) near.push_back(i);
        }
        p.indices.swap(near);
      }
      if (p.indices.size() >= 100) {
        trimLaterally(cloud, &p);
        detail::fitPlane(cloud, &p);
        if (accept(p)) continue;
      }
    }
    std::vector<int> remaining = group;
    // A group may hold several flights, their handrails and bits of floor: take the best
    // stair-like plane (RANSAC, inliers within the sawtooth's band), then look again.
    for (int flight = 0; flight < 16 && remaining.size() >= 100; ++flight) {
      std::uniform_int_distribution<std::size_t> pick(0, remaining.size() - 1);
      std::size_t best_count = 0;
      Vec3 best_n = Vec3::UnitZ(), best_c = Vec3::Zero();
      for (int it = 0; it < 300; ++it) {
        const Vec3 a = cloud.points[static_cast<std::size_t>(remaining[pick(rng)])].cast<double>();
        const Vec3 b = cloud.points[static_cast<std::size_t>(remaining[pick(rng)])].cast<double>();
        const Vec3 c = cloud.points[static_cast<std::size_t>(remaining[pick(rng)])].cast<double>();
        Vec3 n = (b - a).cross(c - a);
        if (n.norm() < 1e-6) continue;
        n.normalize();
        const double incl = inclinationRad(n) / kDeg;
        if (incl < 15.0 || incl > 50.0) continue;
        std::size_t count = 0;
        for (int i : remaining) count += std::abs(n.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - a)) <= band ? 1 : 0;
        if (count > best_count) best_count = count, best_n = n, best_c = a;
      }
      if (best_count < 100) break;
      std::vector<bool> taken_now(cloud.points.size(), false);
      for (int i : remaining) {  // the RANSAC inliers leave the pool whatever they turn out to be
        if (std::abs(best_n.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - best_c)) <= band) {
          taken_now[static_cast<std::size_t>(i)] = true;
        }
      }
      PlaneCandidate p;
      for (int pass = 0; pass < 3; ++pass) {  // inliers of the best plane, trimmed and refitted
        p.indices.clear();
        for (int i : remaining) {
          if (std::abs(best_n.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - best_c)) <= band) p.indices.push_back(i);
        }
        if (p.indices.size() < 100) break;
        keepLargestComponent(cloud, &p.indices);
        if (p.indices.size() < 100) break;
        trimLaterally(cloud, &p);
        if (p.indices.size() < 100) break;
        detail::fitPlane(cloud, &p);
        best_n = p.normal;
        best_c = p.centroid;
      }
      for (int i : p.indices) taken_now[static_cast<std::size_t>(i)] = true;
      std::vector<int> next;
      for (int i : remaining) {
        if (!taken_now[static_cast<std::size_t>(i)]) next.push_back(i);
      }
      remaining.swap(next);
      detail::fitPlane(cloud, &p);
      accept(p);
    }
  }
  std::vector<int> rest;
  for (int i : *clutter) {
    if (!used[static_cast<std::size_t>(i)]) rest.push_back(i);
  }
  clutter->swap(rest);
  return flights;
}

}  // namespace

Status classifyPlanes(const AnalysedCloud& cloud, const Segments& segments, const ClassifyConfig& config,
                      ClassifiedPlanes* out) {
  *out = ClassifiedPlanes{};
  std::vector<bool> in_segment(cloud.points.size(), false);
  for (const std::vector<int>& cluster : segments.clusters) {
    PlaneCandidate p;
    p.indices = cluster;
    for (int i : cluster) in_segment[static_cast<std::size_t>(i)] = true;
    detail::fitPlane(cloud, &p);
    const double incl = p.inclination_rad;
    if (p.rms_m > config.max_plane_rms_m) {
      out->clutter.insert(out->clutter.end(), cluster.begin(), cluster.end());
    } else if (incl <= config.max_traversable_deg * kDeg) {
      p.kind = kindOf(incl, config);
      out->traversable.push_back(std::move(p));
    } else if (incl >= config.min_vertical_deg * kDeg) {
      out->vertical.push_back(std::move(p));
    } else {
      out->clutter.insert(out->clutter.end(), cluster.begin(), cluster.end());
    }
  }
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (!in_segment[i]) out->clutter.push_back(static_cast<int>(i));
  }
  std::sort(out->clutter.begin(), out->clutter.end());
  return Status::Ok();
}

int mergeStairs(const AnalysedCloud& cloud, const StairConfig& config,
                ClassifiedPlanes* planes) {
  std::vector<bool> remove_traversable(planes->traversable.size(), false);
  std::vector<bool> remove_vertical(planes->vertical.size(), false);
  // Tread candidates: near-level, shallow traversable segments.
  std::vector<int> treads;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    const PlaneCandidate& p = planes->traversable[k];
    if (p.inclination_rad > 10.0 * kDeg) continue;
    if (minorHorizontalExtent(cloud, p.indices) > config.max_tread_depth_m) continue;
    treads.push_back(static_cast<int>(k));
  }
  // Clutter lying on the planes found so far is theirs; what is left, with the small tread
  // and riser segments, holds the flights whose steps did not segment cleanly.
  absorbClutter(cloud, 0.04, 0.0, 3, 0, planes);
  std::vector<int> pool = planes->clutter;
  for (int t : treads) {
    const PlaneCandidate& p = planes->traversable[static_cast<std::size_t>(t)];
    if (detail::projectedArea(cloud, p, kAreaCellM) >= 1.0) continue;
    pool.insert(pool.end(), p.indices.begin(), p.indices.end());
  }
  for (const PlaneCandidate& p : planes->vertical) {
    const double dz = detail::heightSpan(cloud, p.indices);
    if (dz > config.max_riser_m + 0.1) continue;
    pool.insert(pool.end(), p.indices.begin(), p.indices.end());
  }
  std::sort(pool.begin(), pool.end());
  std::vector<PlaneCandidate> stairs = stairsFromClutter(cloud, config, &pool);
  {
    std::vector<bool> used(cloud.points.size(), false);
    for (const PlaneCandidate& st : stairs) {
      for (int i : st.indices) used[static_cast<std::size_t>(i)] = true;
    }
    std::vector<int> rest;
    for (int i : planes->clutter) {
      if (!used[static_cast<std::size_t>(i)]) rest.push_back(i);
    }
    planes->clutter.swap(rest);
    // Segments that gave most of their points to a flight are gone; their rest is clutter.
    auto prune = [&](std::vector<PlaneCandidate>& segs, std::vector<bool>& removed) {
      for (std::size_t k = 0; k < segs.size(); ++k) {
        std::vector<int> left;
        for (int i : segs[k].indices) {
          if (!used[static_cast<std::size_t>(i)]) left.push_back(i);
        }
        if (left.size() == segs[k].indices.size()) continue;
        if (left.size() * 10 < segs[k].indices.size() * 7) {
          removed[k] = true;
          planes->clutter.insert(planes->clutter.end(), left.begin(), left.end());
        } else {
          segs[k].indices.swap(left);
        }
      }
    };
    prune(planes->traversable, remove_traversable);
    prune(planes->vertical, remove_vertical);
  }
  // Treads that segmented well enough: a flight is a chain of them rising step by step.
  {
    std::vector<int> left;
    for (int t : treads) {
      if (!remove_traversable[static_cast<std::size_t>(t)]) left.push_back(t);
    }
    treads.swap(left);
  }
  // Horizontal adjacency of treads on a 2D hash of cell max_tread_gap_m.
  const double cell = config.max_tread_gap_m;
  std::unordered_map<std::int64_t, std::vector<int>> grid;  // cell -> tread slots
  for (std::size_t t = 0; t < treads.size(); ++t) {
    for (int i : planes->traversable[static_cast<std::size_t>(treads[t])].indices) {
      const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
      auto& v = grid[cellKey(cellIndex(q.x(), cell), cellIndex(q.y(), cell), 0)];
      if (std::find(v.begin(), v.end(), static_cast<int>(t)) == v.end()) v.push_back(static_cast<int>(t));
    }
  }
  detail::DisjointSets sets(treads.size());
  for (const auto& [key, slots] : grid) {
    int x, y, z;
    detail::cellCoords(key, &x, &y, &z);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const auto it = grid.find(cellKey(x + dx, y + dy, 0));
        if (it == grid.end()) continue;
        for (int a : slots) {
          for (int b : it->second) {
            if (a >= b) continue;
            const double dz = std::abs(planes->traversable[static_cast<std::size_t>(treads[static_cast<std::size_t>(a)])].centroid.z() -
                                       planes->traversable[static_cast<std::size_t>(treads[static_cast<std::size_t>(b)])].centroid.z());
            if (dz >= config.min_riser_m && dz <= config.max_riser_m) sets.unite(a, b);
          }
        }
      }
    }
  }
  std::map<int, std::vector<int>> flights;  // root -> tread slots
  for (std::size_t t = 0; t < treads.size(); ++t) flights[sets.find(static_cast<int>(t))].push_back(static_cast<int>(t));

  for (const auto& [root, slots] : flights) {
    // Distinct step heights (treads split by region growing share one height).
    std::vector<double> zs;
    for (int s : slots) zs.push_back(planes->traversable[static_cast<std::size_t>(treads[static_cast<std::size_t>(s)])].centroid.z());
    std::sort(zs.begin(), zs.end());
    int levels = zs.empty() ? 0 : 1;
    for (std::size_t k = 1; k < zs.size(); ++k) levels += zs[k] - zs[k - 1] > config.min_riser_m / 2 ? 1 : 0;
    if (levels < config.min_treads) continue;
    PlaneCandidate stair;
    for (int s : slots) {
      const std::size_t k = static_cast<std::size_t>(treads[static_cast<std::size_t>(s)]);
      stair.indices.insert(stair.indices.end(), planes->traversable[k].indices.begin(), planes->traversable[k].indices.end());
      remove_traversable[k] = true;
    }
    std::sort(stair.indices.begin(), stair.indices.end());
    detail::fitPlane(cloud, &stair);
    stair.kind = PlaneKind::kStair;
    if (stair.inclination_rad > 50.0 * kDeg || stair.inclination_rad < 5.0 * kDeg) {
      // Not a flight after all: hand the parts back.
      for (int s : slots) remove_traversable[static_cast<std::size_t>(treads[static_cast<std::size_t>(s)])] = false;
      continue;
    }
    stairs.push_back(std::move(stair));
  }
  for (PlaneCandidate& stair : stairs) absorbRisers(cloud, config, &stair, &planes->vertical, &remove_vertical);
  // Small level segments on a flight (treads that did segment) join it.
  std::vector<PlaneCandidate> kept;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    if (remove_traversable[k]) continue;
    PlaneCandidate& p = planes->traversable[k];
    bool joined = false;
    if (detail::projectedArea(cloud, p, kAreaCellM) < 1.0) {
      for (PlaneCandidate& stair : stairs) {
        std::size_t near = 0;
        for (int i : p.indices) {
          near += std::abs(stair.normal.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>()) - stair.offset()) <=
                          config.max_riser_m
                      ? 1
                      : 0;
        }
        if (near * 10 < p.indices.size() * 9 || !touches(cloud, stair.indices, p.indices)) continue;
        stair.indices.insert(stair.indices.end(), p.indices.begin(), p.indices.end());
        joined = true;
        break;
      }
    }
    if (!joined) kept.push_back(std::move(p));
  }
  for (PlaneCandidate& stair : stairs) {
    std::sort(stair.indices.begin(), stair.indices.end());
    detail::fitPlane(cloud, &stair);
  }
  std::vector<PlaneCandidate> kept_vertical;
  for (std::size_t k = 0; k < planes->vertical.size(); ++k) {
    if (!remove_vertical[k]) kept_vertical.push_back(std::move(planes->vertical[k]));
  }
  const int found = static_cast<int>(stairs.size());
  for (PlaneCandidate& s : stairs) kept.push_back(std::move(s));
  planes->traversable.swap(kept);
  planes->vertical.swap(kept_vertical);
  // Edge points of treads and risers (blended normals) are left as clutter by region
  // growing: they belong to the flight.
  absorbClutter(cloud, 0.0, config.max_riser_m * 0.6, 0, 2, planes);
  return found;
}

MergeCounts mergePlanes(const AnalysedCloud& cloud, const MergeConfig& config, const ClassifyConfig& classify,
                        ClassifiedPlanes* planes) {
  MergeCounts counts;
  std::vector<PlaneCandidate>& tp = planes->traversable;
  // 1. Coplanar adjacent planes (never across kinds: a stair stays a stair).
  {
    const std::vector<int> labels = labelPoints(cloud.points.size(), tp);
    detail::DisjointSets sets(tp.size());
    for (const auto& [a, b] : detail::adjacentLabels(cloud, labels, config.adjacency_m)) {
      const PlaneCandidate& pa = tp[static_cast<std::size_t>(a)];
      const PlaneCandidate& pb = tp[static_cast<std::size_t>(b)];
      if ((pa.kind == PlaneKind::kStair) != (pb.kind == PlaneKind::kStair)) continue;
      if (std::acos(std::min(1.0, std::abs(pa.normal.dot(pb.normal)))) > config.coplanar_angle_deg * kDeg) continue;
      if (std::abs(pa.normal.dot(pb.centroid) - pa.offset()) > config.coplanar_offset_m) continue;
      if (std::abs(pb.normal.dot(pa.centroid) - pb.offset()) > config.coplanar_offset_m) continue;
      sets.unite(a, b);
    }
    std::map<int, std::vector<int>> groups;
    for (std::size_t k = 0; k < tp.size(); ++k) groups[sets.find(static_cast<int>(k))].push_back(static_cast<int>(k));
    std::vector<PlaneCandidate> merged;
    for (const auto& [root, members] : groups) {
      PlaneCandidate p;
      p.kind = tp[static_cast<std::size_t>(root)].kind;
      for (int m : members) {
        const auto& idx = tp[static_cast<std::size_t>(m)].indices;
        p.indices.insert(p.indices.end(), idx.begin(), idx.end());
      }
      counts.merged += static_cast<int>(members.size()) - 1;
      std::sort(p.indices.begin(), p.indices.end());
      detail::fitPlane(cloud, &p);
      if (p.kind != PlaneKind::kStair) p.kind = kindOf(p.inclination_rad, classify);
      merged.push_back(std::move(p));
    }
    tp.swap(merged);
  }
  // 2. Slab undersides: a plane with parallel planes close above covering most of it.
  {
    std::vector<bool> drop(tp.size(), false);
    for (std::size_t k = 0; k < tp.size(); ++k) {
      const PlaneCandidate& p = tp[k];
      const Isometry3 inv = makePlaneFrame(p.normal, Vec3::UnitX(), p.centroid).inverse();
      std::unordered_set<std::int64_t> own, covered;
      for (int i : p.indices) {
        const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
        own.insert(cellKey(cellIndex(q.x(), 0.2), cellIndex(q.y(), 0.2), 0));
      }
      for (std::size_t j = 0; j < tp.size(); ++j) {
        if (j == k) continue;
        const PlaneCandidate& o = tp[j];
        if (std::acos(std::min(1.0, std::abs(p.normal.dot(o.normal)))) > 10.0 * kDeg) continue;
        const double above = p.normal.dot(o.centroid) - p.offset();
        if (above < 0.03 || above > config.max_slab_thickness_m + 0.1) continue;
        for (int i : o.indices) {
          const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
          if (q.z() < 0.03 || q.z() > config.max_slab_thickness_m) continue;
          const std::int64_t c = cellKey(cellIndex(q.x(), 0.2), cellIndex(q.y(), 0.2), 0);
          if (own.count(c)) covered.insert(c);
        }
      }
      if (!own.empty() && static_cast<double>(covered.size()) >= config.thickness_cover * static_cast<double>(own.size())) {
        drop[k] = true;
      }
    }
    std::vector<PlaneCandidate> kept;
    for (std::size_t k = 0; k < tp.size(); ++k) {
      if (drop[k]) {
        ++counts.dropped_undersides;  // invisible from above: neither a plane nor an obstacle
      } else {
        kept.push_back(std::move(tp[k]));
      }
    }
    tp.swap(kept);
  }
  // 3. Too small or too narrow to drive on (a wall's top): clutter, so an obstacle where it stands.
  {
    std::vector<PlaneCandidate> kept;
    for (PlaneCandidate& p : tp) {
      if (detail::projectedArea(cloud, p, kAreaCellM) < classify.min_plane_area_m2 ||
          planeWidth(cloud, p) < classify.min_plane_width_m) {
        planes->clutter.insert(planes->clutter.end(), p.indices.begin(), p.indices.end());
      } else {
        kept.push_back(std::move(p));
      }
    }
    tp.swap(kept);
  }
  std::sort(planes->clutter.begin(), planes->clutter.end());
  absorbClutter(cloud, 0.04, 0.15, 3, 0, planes);
  for (PlaneCandidate& p : tp) detail::fitPlane(cloud, &p);
  // Deterministic order: by height, then x, then y of the centroid.
  std::sort(tp.begin(), tp.end(), [](const PlaneCandidate& a, const PlaneCandidate& b) {
    if (std::abs(a.centroid.z() - b.centroid.z()) > 1e-6) return a.centroid.z() < b.centroid.z();
    if (std::abs(a.centroid.x() - b.centroid.x()) > 1e-6) return a.centroid.x() < b.centroid.x();
    return a.centroid.y() < b.centroid.y();
  });
  return counts;
}

}  // namespace planemap::compiler
