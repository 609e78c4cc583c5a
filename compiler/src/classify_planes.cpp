// Stage 3 (Merge, Sec. III): plane fits, classification by inclination, coplanar adjacent
// planes merged, slab undersides dropped. The stair flights are merged in between
// (stair_flights.cpp).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_set>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler {
namespace {

using detail::cellIndex;
using detail::cellKey;
using detail::kAreaCellM;
using detail::kDeg;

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


/// True for the planes that are slab undersides: a parallel plane close above covers most of
/// them. Only planes of at least `min_area_m2` count, as undersides and as cover.
std::vector<bool> slabUndersides(const AnalysedCloud& cloud, const std::vector<PlaneCandidate>& tp,
                                 const MergeConfig& config, double min_area_m2) {
  std::vector<bool> big(tp.size(), true), drop(tp.size(), false);
  // Cover is counted on cells no finer than the points (on a sparse scan a 0.2 m cell of the
  // underside rarely holds a point of the top, however fully the top covers it).
  const double cell = std::max(0.2, 2.5 * detail::medianSpacing(cloud));
  if (min_area_m2 > 0.0) {
    for (std::size_t k = 0; k < tp.size(); ++k) big[k] = detail::projectedArea(cloud, tp[k], kAreaCellM) >= min_area_m2;
  }
  for (std::size_t k = 0; k < tp.size(); ++k) {
    if (!big[k]) continue;
    const PlaneCandidate& p = tp[k];
    const Isometry3 inv = makePlaneFrame(p.normal, Vec3::UnitX(), p.centroid).inverse();
    std::unordered_set<std::int64_t> own, covered;
    for (int i : p.indices) {
      const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
      own.insert(cellKey(cellIndex(q.x(), cell), cellIndex(q.y(), cell), 0));
    }
    for (std::size_t j = 0; j < tp.size(); ++j) {
      if (j == k || !big[j]) continue;
      const PlaneCandidate& o = tp[j];
      if (std::acos(std::min(1.0, std::abs(p.normal.dot(o.normal)))) > 10.0 * kDeg) continue;
      const double above = p.normal.dot(o.centroid) - p.offset();
      if (above < 0.03 || above > config.max_slab_thickness_m + 0.1) continue;
      for (int i : o.indices) {
        const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
        if (q.z() < 0.03 || q.z() > config.max_slab_thickness_m) continue;
        const std::int64_t c = cellKey(cellIndex(q.x(), cell), cellIndex(q.y(), cell), 0);
        if (own.count(c)) covered.insert(c);
      }
    }
    drop[k] = !own.empty() && static_cast<double>(covered.size()) >= config.thickness_cover * static_cast<double>(own.size());
  }
  return drop;
}

/// Drops the slab undersides among the planes (invisible from above: neither a plane nor an
/// obstacle). Returns how many.
int dropUndersides(std::vector<PlaneCandidate>& tp, const MergeConfig& config, double min_area_m2,
                   const AnalysedCloud& cloud) {
  const std::vector<bool> drop = slabUndersides(cloud, tp, config, min_area_m2);
  std::vector<PlaneCandidate> kept;
  for (std::size_t k = 0; k < tp.size(); ++k) {
    if (!drop[k]) kept.push_back(std::move(tp[k]));
  }
  const int dropped = static_cast<int>(tp.size() - kept.size());
  tp.swap(kept);
  return dropped;
}

/// The level planes at a stair flight's top or bottom: some of their points within 0.3 m of
/// the flight's points that lie in its top or bottom 0.5 m of height, at that end's height.
std::vector<bool> landingsAtFlightEnds(const AnalysedCloud& cloud, const std::vector<PlaneCandidate>& tp,
                                       const ClassifyConfig& classify) {
  const double cell = 0.3;
  std::vector<bool> out(tp.size(), false);
  for (const PlaneCandidate& st : tp) {
    if (st.kind != PlaneKind::kStair || st.indices.empty()) continue;
    double zlo = 1e300, zhi = -1e300;
    for (int i : st.indices) {
      zlo = std::min(zlo, static_cast<double>(cloud.points[static_cast<std::size_t>(i)].z()));
      zhi = std::max(zhi, static_cast<double>(cloud.points[static_cast<std::size_t>(i)].z()));
    }
    std::unordered_set<std::int64_t> ends;  // cells of the flight's end points
    for (int i : st.indices) {
      const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
      if (q.z() > zlo + 0.5 && q.z() < zhi - 0.5) continue;
      ends.insert(cellKey(cellIndex(q.x(), cell), cellIndex(q.y(), cell), cellIndex(q.z(), cell)));
    }
    for (std::size_t k = 0; k < tp.size(); ++k) {
      const PlaneCandidate& p = tp[k];
      if (out[k] || p.kind != PlaneKind::kFloor || p.inclination_rad > classify.floor_max_deg * kDeg) continue;
      const double z = p.centroid.z();
      if (std::min(std::abs(z - zlo), std::abs(z - zhi)) > 0.3) continue;
      for (int i : p.indices) {
        const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
        const int cx = cellIndex(q.x(), cell), cy = cellIndex(q.y(), cell), cz = cellIndex(q.z(), cell);
        bool near = false;
        for (int d = 0; d < 27 && !near; ++d) near = ends.count(cellKey(cx + d % 3 - 1, cy + (d / 3) % 3 - 1, cz + d / 9 - 1)) > 0;
        if (near) {
          out[k] = true;
          break;
        }
      }
    }
  }
  return out;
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

MergeCounts mergePlanes(const AnalysedCloud& cloud, const MergeConfig& config, const ClassifyConfig& classify,
                        ClassifiedPlanes* planes) {
  MergeCounts counts;
  std::vector<PlaneCandidate>& tp = planes->traversable;
  // 1. Coplanar adjacent planes (never across kinds: a stair stays a stair).
  {
    const std::vector<int> labels = labelPoints(cloud.points.size(), tp);
    detail::DisjointSets sets(tp.size());
    // Neighbouring points of a sparse cloud (a voxel map) lie a spacing apart.
    const double spacing = detail::medianSpacing(cloud);
    const double adjacency = std::max(config.adjacency_m, 1.5 * spacing);
    std::vector<std::pair<int, int>> pairs = detail::adjacentLabels(cloud, labels, adjacency);
    // Coplanar floors a gap apart are one floor too: on a sparse scan region growing leaves a
    // margin as wide as a normal's neighbourhood unsegmented along every wall, and a storey's
    // rooms come out as pieces a wall and two margins apart (the grid still keeps them apart
    // where nothing joins them).
    {
      std::vector<int> floor_labels(labels.size(), -1);
      for (std::size_t i = 0; i < labels.size(); ++i) {
        if (labels[i] >= 0 && tp[static_cast<std::size_t>(labels[i])].kind == PlaneKind::kFloor) floor_labels[i] = labels[i];
      }
      const double gap = std::max(adjacency, config.floor_gap_spacings * spacing);
      if (gap > adjacency) {
        for (const auto& pr : detail::adjacentLabels(cloud, floor_labels, 0.5 * gap)) pairs.push_back(pr);
      }
    }
    for (const auto& [a, b] : pairs) {
      const PlaneCandidate& pa = tp[static_cast<std::size_t>(a)];
      const PlaneCandidate& pb = tp[static_cast<std::size_t>(b)];
      if ((pa.kind == PlaneKind::kStair) != (pb.kind == PlaneKind::kStair)) continue;
      // Two ramp pieces fitted through their own terraces were cut apart on purpose.
      if (pa.kind != PlaneKind::kStair && !pa.fixed_normal.isZero() && !pb.fixed_normal.isZero()) continue;
      if (std::acos(std::min(1.0, std::abs(pa.normal.dot(pb.normal)))) > config.coplanar_angle_deg * kDeg) continue;
      // Each one's centroid on the other's plane; for a floor and a smaller piece inclined up
      // to twice floor_max_deg, also enough: the piece's points on the floor's plane (a floor
      // piece tilted by a few degrees by noise, even into a "ramp", lies far off a large
      // floor's plane at the large one's centroid, metres away). Steeper pieces are left out:
      // one merge of this kind may chain a ramp into a floor through the others.
      const bool centroids = std::abs(pa.normal.dot(pb.centroid) - pa.offset()) <= config.coplanar_offset_m &&
                             std::abs(pb.normal.dot(pa.centroid) - pb.offset()) <= config.coplanar_offset_m;
      if (!centroids) {
        const PlaneCandidate& big = pa.indices.size() >= pb.indices.size() ? pa : pb;
        const PlaneCandidate& small = &big == &pa ? pb : pa;
        if (big.kind != PlaneKind::kFloor || small.kind == PlaneKind::kStair || !small.fixed_normal.isZero() ||
            small.inclination_rad > 2.0 * classify.floor_max_deg * kDeg) {
          continue;
        }
        if (detail::fractionOnPlane(cloud, big, small.indices, config.coplanar_offset_m) < 0.9) continue;
      }
      sets.unite(a, b);
    }
    std::map<int, std::vector<int>> groups;
    for (std::size_t k = 0; k < tp.size(); ++k) groups[sets.find(static_cast<int>(k))].push_back(static_cast<int>(k));
    std::vector<PlaneCandidate> merged;
    for (const auto& [root, members] : groups) {
      PlaneCandidate p;
      p.kind = tp[static_cast<std::size_t>(root)].kind;
      // A ramp piece left alone keeps its normal fitted through its terraces' centres (a fit of
      // the staircase itself is shallow); a stair is refitted by PCA.
      if (members.size() == 1 && p.kind != PlaneKind::kStair) p.fixed_normal = tp[static_cast<std::size_t>(root)].fixed_normal;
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
  // 2. Slab undersides.
  counts.dropped_undersides = dropUndersides(tp, config, 0.0, cloud);
  // 3. Too small or too narrow to drive on (a wall's top): clutter, so an obstacle where it
  //    stands. But a level plane at the end of a stair flight is the landing that joins it to
  //    the next flight, however small the flights leave it (a quarter landing a flight wide
  //    loses half a tread to each flight): it stays down to min_landing_area_m2.
  {
    const std::vector<bool> landing = landingsAtFlightEnds(cloud, tp, classify);
    // Areas on cells no finer than the points: on a scan of a few points per m^2 a 0.1 m cell
    // holds at most one point, and an 11 m^2 landing of 100 points measured 1 m^2.
    const double area_cell = std::max(kAreaCellM, 2.5 * detail::medianSpacing(cloud));
    std::vector<PlaneCandidate> kept;
    for (std::size_t k = 0; k < tp.size(); ++k) {
      PlaneCandidate& p = tp[k];
      const double min_area = landing[k] ? classify.min_landing_area_m2 : classify.min_plane_area_m2;
      if (detail::projectedArea(cloud, p, area_cell) < min_area || planeWidth(cloud, p) < classify.min_plane_width_m) {
        planes->clutter.insert(planes->clutter.end(), p.indices.begin(), p.indices.end());
      } else {
        kept.push_back(std::move(p));
      }
    }
    tp.swap(kept);
  }
  std::sort(planes->clutter.begin(), planes->clutter.end());
  detail::absorbClutter(cloud, 0.04, 0.15, 3, 0, planes);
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
