// Samples a scene's surfaces into a noisy point cloud. Points that would lie inside another
// solid (a floor under a wall, the foot of a ramp inside the slab) are dropped, as a scanner
// would never see them. The random stream is mt19937_64 with our own uniform and Gaussian
// transforms, so the same seed gives the same bytes on every platform.
#include <algorithm>
#include <cmath>

#include "planemap/common/geometry.hpp"
#include "scan_visibility.hpp"
#include "scene.hpp"
#include "scene_geometry.hpp"
#include "scene_random.hpp"
#include "scene_solids.hpp"

namespace planemap::scenes {
namespace {

/// A sampled surface point: where it is, where the noisy scan puts it, and the truth plane
/// it belongs to (-1: not a traversable surface).
struct Candidate {
  Vec3 clean;
  Eigen::Vector3f noisy;
  int plane;
};

class Sampler {
 public:
  Sampler(const SampleConfig& cfg, const std::vector<Solid>& solids, const SolidGrid& index)
      : cfg_(cfg), rng_(cfg.seed), solids_(solids), index_(index) {}

  std::vector<Candidate> candidates;
  int plane = -1;  ///< the truth plane the next points belong to

  /// Points uniformly on the parallelogram origin + a*u + b*v, a, b in [0, 1].
  void rect(int source, const Vec3& origin, const Vec3& u, const Vec3& v) {
    const double area = u.cross(v).norm();
    const std::size_t n = rng_.count(area * cfg_.density_per_m2);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = rng_.uniform(), b = rng_.uniform();
      emit(source, origin + a * u + b * v);
    }
  }

  /// Points on a parallelogram, kept where keep(a, b) holds (a region of it).
  template <typename Keep>
  void region(int source, const Vec3& origin, const Vec3& u, const Vec3& v, Keep keep) {
    const double area = u.cross(v).norm();
    const std::size_t n = rng_.count(area * cfg_.density_per_m2);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = rng_.uniform(), b = rng_.uniform();
      if (keep(a, b)) emit(source, origin + a * u + b * v);
    }
  }

  void box(int source, const OrientedBox& b) {
    for (int axis = 0; axis < 3; ++axis) {
      const int j = (axis + 1) % 3, k = (axis + 2) % 3;
      const Vec3 u = b.axes.col(j) * 2 * b.half[j], v = b.axes.col(k) * 2 * b.half[k];
      for (double side : {-1.0, 1.0}) {
        const Vec3 face_center = b.center + side * b.axes.col(axis) * b.half[axis];
        rect(source, face_center - u / 2 - v / 2, u, v);
      }
    }
  }

  Random& random() { return rng_; }

 private:
  void emit(int source, const Vec3& p) {
    for (int s : index_.near(p)) {
      if (s != source && solids_[static_cast<std::size_t>(s)].contains(p, 0.002)) return;
    }
    const Vec3 q = p + cfg_.noise_m * Vec3(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
    candidates.push_back(Candidate{p, q.cast<float>(), plane});
  }

  SampleConfig cfg_;
  Random rng_;
  const std::vector<Solid>& solids_;
  const SolidGrid& index_;
};

}  // namespace

Status sampleScene(const Scene& scene, const SampleConfig& config, std::vector<Eigen::Vector3f>* points,
                   GroundTruth* truth, SampleStats* stats) {
  if (!(config.density_per_m2 > 0.0) || !std::isfinite(config.density_per_m2)) {
    return Status(StatusCode::kInvalidArgument, "density must be a finite number > 0 points/m^2");
  }
  if (!(config.noise_m >= 0.0) || !std::isfinite(config.noise_m)) {
    return Status(StatusCode::kInvalidArgument, "noise must be a finite number >= 0 m");
  }
  if (!(config.outlier_fraction >= 0.0 && config.outlier_fraction <= 1.0)) {
    return Status(StatusCode::kInvalidArgument, "outlier fraction must be in [0, 1]");
  }
  points->clear();
  // One solid per element, in a fixed order; each element's points skip its own solid.
  std::vector<std::pair<std::size_t, OrientedBox>> boxes;  // solid index, box
  const std::vector<Solid> solids = sceneSolids(scene, &boxes);
  const SolidGrid index(solids, 1.0);
  Sampler sampler(config, solids, index);
  // Truth planes come in this order too: slabs, ramps, stairs.
  const int first_ramp_plane = static_cast<int>(scene.slabs.size());
  const int first_stair_plane = first_ramp_plane + static_cast<int>(scene.ramps.size());

  int source = 0;
  for (const SlabSpec& s : scene.slabs) {
    Eigen::AlignedBox2d bb;
    for (const Vec2& v : s.polygon) bb.extend(v);
    const Vec2 size = bb.sizes();
    const Vec3 o(bb.min().x(), bb.min().y(), s.z_m);
    const Vec3 u(size.x(), 0, 0), v(0, size.y(), 0);
    auto inside = [&](double a, double b) { return slabCovers(s, bb.min() + Vec2(a * size.x(), b * size.y())); };
    sampler.plane = source;
    sampler.region(source, o, u, v, inside);                                        // top
    sampler.plane = -1;
    sampler.region(source, o - Vec3(0, 0, s.thickness_m), u, v, inside);            // underside
    auto edges = [&](const Vec2List& ring) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Vec2& a = ring[i];
        const Vec2& b = ring[(i + 1) % ring.size()];
        sampler.rect(source, Vec3(a.x(), a.y(), s.z_m - s.thickness_m), Vec3(b.x() - a.x(), b.y() - a.y(), 0),
                     Vec3(0, 0, s.thickness_m));
      }
    };
    edges(s.polygon);                                                               // edges
    for (const Vec2List& hole : s.holes) edges(hole);                              // stairwell sides
    ++source;
  }
  // Solid elements also get a bottom face 1 cm below their foot: inside the slab they stand
  // on (so dropped), visible where they span a void (the underside of an upper flight).
  const Vec3 z = Vec3::UnitZ();
  const Vec3 below = -0.01 * z;
  for (std::size_t ri = 0; ri < scene.ramps.size(); ++ri) {
    const RampSpec& r = scene.ramps[ri];
    const Vec3 d = yawDir(r.yaw_deg), l = lateralDir(r.yaw_deg);
    const Vec3 left = r.start - l * r.width_m / 2, across = l * r.width_m;
    sampler.plane = first_ramp_plane + static_cast<int>(ri);
    sampler.rect(source, left, d * r.run_m + z * r.rise_m, across);                // top
    sampler.plane = -1;
    sampler.rect(source, left + d * r.run_m, z * r.rise_m, across);                // back
    sampler.rect(source, left + below, d * r.run_m, across);                       // bottom
    for (const Vec3& side : {Vec3(left), Vec3(left + across)}) {                               // sides
      sampler.region(source, side, d * r.run_m, z * r.rise_m, [](double a, double b) { return b < a; });
    }
    ++source;
  }
  for (std::size_t si = 0; si < scene.stairs.size(); ++si) {
    const StairSpec& st = scene.stairs[si];
    const Vec3 d = yawDir(st.yaw_deg), l = lateralDir(st.yaw_deg);
    const Vec3 left = st.start - l * st.width_m / 2, across = l * st.width_m;
    sampler.plane = first_stair_plane + static_cast<int>(si);
    for (int k = 0; k < st.steps - 1; ++k) {  // treads
      sampler.rect(source, left + d * (k * st.run_m) + z * ((k + 1) * st.rise_m), d * st.run_m, across);
    }
    for (int k = 0; k < st.steps; ++k) {  // risers
      sampler.rect(source, left + d * (k * st.run_m) + z * (k * st.rise_m), z * st.rise_m, across);
    }
    sampler.plane = -1;
    const double len = stairLength(st), height = st.steps * st.rise_m;
    const bool rests = restsOnSlab(scene, st.start, st.start + d * len / 2);
    const double slope = st.rise_m / st.run_m;
    if (rests) {
      sampler.rect(source, left + below, d * len, across);  // bottom
    } else {
      sampler.rect(source, left - z * kUndersideDepthM, d * len + z * (slope * len), across);  // inclined underside
    }
    const double zlo = rests ? 0.0 : -kUndersideDepthM;
    for (const Vec3& side : {Vec3(left), Vec3(left + across)}) {  // sides, under the steps' profile
      sampler.region(source, side + z * zlo, d * len, z * (height - zlo), [&](double a, double b) {
        const double dd = a * len, zz = zlo + b * (height - zlo);
        return zz < stairTop(st, dd) && (rests ? zz > 0.0 : zz > slope * dd - kUndersideDepthM);
      });
    }
    ++source;
  }
  for (const auto& [solid_index, b] : boxes) sampler.box(static_cast<int>(solid_index), b);

  // What the scan saw: the candidates visible from a sensor position.
  std::vector<Candidate>& cand = sampler.candidates;
  std::vector<bool> visible(cand.size(), true);
  if (!config.sensor_path.empty()) {
    const OcclusionGrid grid(solids, index);
    Vec3List clean(cand.size());
    for (std::size_t i = 0; i < cand.size(); ++i) clean[i] = cand[i].clean;
    visible = visiblePoints(grid, clean, config.sensor_path, config.sensor_range_m);
  }
  if (truth) {
    std::vector<std::size_t> total(truth->planes.size(), 0), seen(truth->planes.size(), 0);
    for (std::size_t i = 0; i < cand.size(); ++i) {
      const int p = cand[i].plane;
      if (p < 0 || p >= static_cast<int>(truth->planes.size())) continue;
      ++total[static_cast<std::size_t>(p)];
      seen[static_cast<std::size_t>(p)] += visible[i] ? 1 : 0;
    }
    for (std::size_t p = 0; p < truth->planes.size(); ++p) {
      truth->planes[p].observed_fraction = total[p] ? static_cast<double>(seen[p]) / static_cast<double>(total[p]) : 0.0;
    }
  }
  const bool moved = !config.cloud_from_scene.isApprox(Isometry3::Identity());
  std::size_t kept = 0;
  points->reserve(cand.size());
  Eigen::AlignedBox3d bounds;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    if (!visible[i]) continue;
    bounds.extend(cand[i].clean);
    ++kept;
    if (!moved) {
      points->push_back(cand[i].noisy);
    } else {  // in double: a far translation would round the float sum
      points->push_back((config.cloud_from_scene * cand[i].noisy.cast<double>()).cast<float>());
    }
  }
  // Outliers: uniformly in the bounding box of what was seen (stray returns, mixed pixels).
  std::size_t outliers = 0;
  if (config.outlier_fraction > 0.0 && kept > 0) {
    Random& rng = sampler.random();
    outliers = rng.count(config.outlier_fraction * static_cast<double>(kept));
    const Vec3 lo = bounds.min(), size = bounds.sizes();
    for (std::size_t i = 0; i < outliers; ++i) {
      const Vec3 p = lo + Vec3(rng.uniform() * size.x(), rng.uniform() * size.y(), rng.uniform() * size.z());
      points->push_back((config.cloud_from_scene * p).cast<float>());
    }
  }
  if (stats) {
    stats->candidates = cand.size();
    stats->occluded = cand.size() - kept;
    stats->outliers = outliers;
  }
  if (points->empty()) return Status(StatusCode::kEmptyInput, "scene '" + scene.name + "' produced no points");
  return Status::Ok();
}

}  // namespace planemap::scenes
