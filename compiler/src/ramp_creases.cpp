// Stage "creases": a ramp keeps the points along its crease with a floor only over its own
// width there.
//
// Where a ramp meets a floor, the floor's points near the crease line lie within noise of both
// planes, and their normals blend the two. Region growing hands the ramp a strip of them along
// the line, and the strip is not bounded by the ramp's sides: on random buildings it reached
// 0.3 to 0.5 m past each side (a 0.94 m ramp's crease points spanned 1.91 m). The ramp's
// convex boundary, its connection line (trimmed to where both planes have points) and the
// floor's Overlap/Boundary ring beside the ramp all inherit that width, so the obstacle ring
// reaches past the ramp into the floor and a passage between two ramps, or between a ramp and
// a wall, closes. The ramp's true width at the crease is that of its points just off the
// floor's plane (clear of the floor's noise, still close to the line); crease points beyond it
// are the floor's.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "planemap/compiler/stages.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler {
namespace {

/// Planes closer to parallel than this have no crease worth trimming [rad].
constexpr double kMinCreaseAngleRad = 3.0 * detail::kDeg;
/// The band's width is taken between these quantiles of its points along the line, so that a
/// stray point or two do not widen it.
constexpr double kLowQuantile = 0.02, kHighQuantile = 0.98;
/// Points this many median spacings apart (or merge.adjacency_m, if more) are linked.
constexpr double kLinkSpacings = 1.5;

double quantile(std::vector<double> v, double q) {
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// Points hashed on xy cells of `cell_m`, for "is there a point within cell_m of here".
class PointHash {
 public:
  PointHash(const AnalysedCloud& cloud, double cell_m) : cloud_(cloud), cell_(cell_m) {}
  void add(int i) { cells_[key(point(i))].push_back(i); }
  /// The hashed points within cell_m of p.
  template <class F>
  void forNear(const Vec3& p, F&& f) const {
    const int cx = detail::cellIndex(p.x(), cell_), cy = detail::cellIndex(p.y(), cell_);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(detail::cellKey(cx + dx, cy + dy, 0));
        if (it == cells_.end()) continue;
        for (int j : it->second) {
          if ((point(j) - p).norm() <= cell_) f(j);
        }
      }
    }
  }
  Vec3 point(int i) const { return cloud_.points[static_cast<std::size_t>(i)].cast<double>(); }

 private:
  std::int64_t key(const Vec3& p) const {
    return detail::cellKey(detail::cellIndex(p.x(), cell_), detail::cellIndex(p.y(), cell_), 0);
  }
  const AnalysedCloud& cloud_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

/// The points of `moved` connected to the floor's points through chains of points within
/// cell_m of each other (the strip the ramp took from the floor); the rest are not the floor's.
std::vector<int> joinedToFloor(const AnalysedCloud& cloud, const PlaneCandidate& floor, const std::vector<int>& moved,
                               double cell_m) {
  PointHash floor_points(cloud, cell_m), pending(cloud, cell_m);
  Eigen::AlignedBox3d near_moved;  // only the floor's points near the strip are hashed
  for (int i : moved) near_moved.extend(pending.point(i));
  near_moved.min().array() -= cell_m;
  near_moved.max().array() += cell_m;
  for (int i : floor.indices) {
    if (near_moved.contains(floor_points.point(i))) floor_points.add(i);
  }
  std::unordered_map<int, bool> reached;
  for (int i : moved) {
    pending.add(i);
    reached[i] = false;
  }
  std::vector<int> queue;
  for (int i : moved) {
    bool near = false;
    floor_points.forNear(floor_points.point(i), [&](int) { near = true; });
    if (near) {
      reached[i] = true;
      queue.push_back(i);
    }
  }
  for (std::size_t k = 0; k < queue.size(); ++k) {
    pending.forNear(pending.point(queue[k]), [&](int j) {
      if (reached[j]) return;
      reached[j] = true;
      queue.push_back(j);
    });
  }
  return queue;
}

}  // namespace

int trimRampCreases(const AnalysedCloud& cloud, const CreaseConfig& config, double adjacency_m, ClassifiedPlanes* planes) {
  std::vector<PlaneCandidate>& tp = planes->traversable;
  int given = 0;
  if (std::none_of(tp.begin(), tp.end(), [](const PlaneCandidate& p) { return p.kind == PlaneKind::kRamp; })) return 0;
  // Points within this of each other are linked (as the merge stage links planes; a sparse
  // scan's spacing can exceed adjacency_m).
  const double link_m = std::max(adjacency_m, kLinkSpacings * detail::medianSpacing(cloud));
  for (std::size_t r = 0; r < tp.size(); ++r) {
    // Ramp pieces fitted through a voxel map's terraces (terrace_ramps.cpp) have no region
    // growing's strip: their points lie on lattice heights, and a helix's terraces curve.
    if (tp[r].kind != PlaneKind::kRamp || !tp[r].fixed_normal.isZero()) continue;
    for (std::size_t f = 0; f < tp.size(); ++f) {
      PlaneCandidate& ramp = tp[r];
      PlaneCandidate& floor = tp[f];
      if (floor.kind != PlaneKind::kFloor) continue;
      Vec3 along = ramp.normal.cross(floor.normal);
      if (along.norm() < std::sin(kMinCreaseAngleRad)) continue;
      along.normalize();
      const double crease_m = std::max(config.min_height_m, config.noise_factor * floor.rms_m);
      // The band: the ramp's points from the crease height on, band_length_m further up (or down)
      // the ramp, near enough to the line that a curving ramp keeps its width there.
      const double band_m = config.band_length_m * std::sin(std::max(ramp.inclination_rad, kMinCreaseAngleRad));
      auto height = [&](int i) { return std::abs(floor.normal.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - floor.centroid)); };
      std::vector<double> band;
      bool any_crease = false;
      for (int i : ramp.indices) {
        const double h = height(i);
        if (h < crease_m) any_crease = true;
        else if (h <= crease_m + band_m) band.push_back(along.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>()));
      }
      if (!any_crease || static_cast<int>(band.size()) < config.min_band_points) continue;
      const double lo = quantile(band, kLowQuantile) - config.margin_m, hi = quantile(band, kHighQuantile) + config.margin_m;
      std::vector<int> keep, beyond;
      for (int i : ramp.indices) {
        const double t = along.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>());
        (height(i) < crease_m && (t < lo || t > hi) ? beyond : keep).push_back(i);
      }
      if (beyond.empty()) continue;
      // Only the floor the strip joins trims it: a floor elsewhere at the ramp's height (a
      // room of the same storey) crosses the ramp's plane along the same line and joins none
      // of it. That floor takes what joins it; the rest of the strip, past the ramp's sides
      // either way, is dropped (kept, it widened the ramp by the yard of random building 10
      // and its narrow route failed to plan).
      const std::vector<int> joined = joinedToFloor(cloud, floor, beyond, link_m);
      if (joined.empty()) continue;
      floor.indices.insert(floor.indices.end(), joined.begin(), joined.end());
      given += static_cast<int>(joined.size());
      ramp.indices.swap(keep);
      detail::fitPlane(cloud, &ramp);
    }
  }
  return given;
}

}  // namespace planemap::compiler
