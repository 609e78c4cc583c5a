// Stage 3 (Merge, Sec. III): plane fits, classification by inclination, stair flights merged
// into one inclined plane, coplanar adjacent planes merged, slab undersides dropped.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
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

/// Moves clutter points that lie on a traversable plane into it: points within the plane's
/// footprint grown by `reach_cells` cells and within `tolerance` of the plane, each to the
/// nearest such plane. Stairs take points only inside their footprint.
void absorbClutter(const AnalysedCloud& cloud, double floor_tol_m, double stair_tol_m, int reach_cells,
                   ClassifiedPlanes* planes) {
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
    const int reach = p.kind == PlaneKind::kStair ? 0 : reach_cells;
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

int mergeStairs(const AnalysedCloud& cloud, const StairConfig& config, const ClassifyConfig& classify,
                ClassifiedPlanes* planes) {
  // Tread candidates: near-level, shallow traversable segments.
  std::vector<int> treads;
  std::vector<double> height;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    const PlaneCandidate& p = planes->traversable[k];
    if (p.inclination_rad > 10.0 * kDeg) continue;
    if (minorHorizontalExtent(cloud, p.indices) > config.max_tread_depth_m) continue;
    treads.push_back(static_cast<int>(k));
  }
  if (treads.size() < static_cast<std::size_t>(config.min_treads)) return 0;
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
  std::vector<std::vector<int>> neighbours(treads.size());
  for (const auto& [key, slots] : grid) {
    const int x = static_cast<int>((key << 43) >> 43), y = static_cast<int>((key << 22) >> 43);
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

  std::vector<bool> remove_traversable(planes->traversable.size(), false);
  std::vector<bool> remove_vertical(planes->vertical.size(), false);
  std::vector<PlaneCandidate> stairs;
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
    // Risers: low vertical segments next to the flight's treads.
    std::unordered_set<std::int64_t> near;
    const double rc = 0.1;
    for (int i : stair.indices) {
      const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
      near.insert(cellKey(cellIndex(q.x(), rc), cellIndex(q.y(), rc), cellIndex(q.z(), rc)));
    }
    for (std::size_t v = 0; v < planes->vertical.size(); ++v) {
      if (remove_vertical[v]) continue;
      const PlaneCandidate& p = planes->vertical[v];
      float zlo = 1e30f, zhi = -1e30f;
      for (int i : p.indices) {
        zlo = std::min(zlo, cloud.points[static_cast<std::size_t>(i)].z());
        zhi = std::max(zhi, cloud.points[static_cast<std::size_t>(i)].z());
      }
      if (zhi - zlo > config.max_riser_m + 0.05) continue;
      bool touches = false;
      for (int i : p.indices) {
        const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
        const int cx = cellIndex(q.x(), rc), cy = cellIndex(q.y(), rc), cz = cellIndex(q.z(), rc);
        for (int d = 0; d < 27 && !touches; ++d) touches = near.count(cellKey(cx + d % 3 - 1, cy + (d / 3) % 3 - 1, cz + d / 9 - 1)) > 0;
        if (touches) break;
      }
      if (!touches) continue;
      stair.indices.insert(stair.indices.end(), p.indices.begin(), p.indices.end());
      remove_vertical[v] = true;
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
  std::vector<PlaneCandidate> kept;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    if (!remove_traversable[k]) kept.push_back(std::move(planes->traversable[k]));
  }
  std::vector<PlaneCandidate> kept_vertical;
  for (std::size_t k = 0; k < planes->vertical.size(); ++k) {
    if (!remove_vertical[k]) kept_vertical.push_back(std::move(planes->vertical[k]));
  }
  const int found = static_cast<int>(stairs.size());
  for (PlaneCandidate& s : stairs) kept.push_back(std::move(s));
  planes->traversable.swap(kept);
  planes->vertical.swap(kept_vertical);
  (void)classify;
  // Edge points of treads and risers (blended normals) are left as clutter by region
  // growing: they belong to the flight.
  absorbClutter(cloud, 0.0, config.max_riser_m * 0.6, 0, planes);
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
        ++counts.dropped_undersides;
        planes->clutter.insert(planes->clutter.end(), tp[k].indices.begin(), tp[k].indices.end());
      } else {
        kept.push_back(std::move(tp[k]));
      }
    }
    tp.swap(kept);
  }
  // 3. Too small to drive on: clutter (and so an obstacle where it stands).
  {
    std::vector<PlaneCandidate> kept;
    for (PlaneCandidate& p : tp) {
      if (detail::projectedArea(cloud, p, kAreaCellM) < classify.min_plane_area_m2) {
        planes->clutter.insert(planes->clutter.end(), p.indices.begin(), p.indices.end());
      } else {
        kept.push_back(std::move(p));
      }
    }
    tp.swap(kept);
  }
  std::sort(planes->clutter.begin(), planes->clutter.end());
  absorbClutter(cloud, 0.04, 0.15, 3, planes);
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
