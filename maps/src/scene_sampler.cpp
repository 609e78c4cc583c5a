// Samples a scene's surfaces into a noisy point cloud. Points that would lie inside another
// solid (a floor under a wall, the foot of a ramp inside the slab) are dropped, as a scanner
// would never see them. The random stream is mt19937_64 with our own uniform and Gaussian
// transforms, so the same seed gives the same bytes on every platform.
#include <algorithm>
#include <cmath>
#include <random>

#include "planemap/common/geometry.hpp"
#include "scene.hpp"
#include "scene_geometry.hpp"

namespace planemap::scenes {
namespace {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 1e-300) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  /// Whole number of samples for an expected count (the fraction decided at random).
  std::size_t count(double expected) {
    const double base = std::floor(expected);
    return static_cast<std::size_t>(base) + (uniform() < expected - base ? 1 : 0);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A solid that hides surface points inside it. Ramps and stairs also hide what lies on
/// their far end face (the edge of the slab they climb to, which they abut) and under their
/// bottom face (the floor they stand on).
struct Solid {
  enum class Type { kBox, kPrism, kRamp, kStair } type = Type::kBox;
  OrientedBox box;
  const SlabSpec* slab = nullptr;
  const RampSpec* ramp = nullptr;
  const StairSpec* stair = nullptr;
  bool rests = true;  ///< ramps and stairs: solid down to the foot, else an inclined underside
  Eigen::AlignedBox3d aabb;

  bool contains(const Vec3& p, double margin) const {
    if (!aabb.contains(p)) return false;
    switch (type) {
      case Type::kBox: {
        const Vec3 q = box.axes.transpose() * (p - box.center);
        return (q.cwiseAbs().array() < box.half.array() - margin).all();
      }
      case Type::kPrism:
        return p.z() < slab->z_m - margin && p.z() > slab->z_m - slab->thickness_m + margin &&
               pointInPolygon(slab->polygon, p.head<2>());
      case Type::kRamp: {
        const Vec3 r = p - ramp->start;
        const double d = r.dot(yawDir(ramp->yaw_deg)), l = r.dot(lateralDir(ramp->yaw_deg));
        return d > margin && d < ramp->run_m + margin && std::abs(l) < ramp->width_m / 2 - margin &&
               r.z() > -margin && r.z() < ramp->rise_m * d / ramp->run_m - margin;
      }
      case Type::kStair: {
        const Vec3 r = p - stair->start;
        const double d = r.dot(yawDir(stair->yaw_deg)), l = r.dot(lateralDir(stair->yaw_deg));
        const double bottom = rests ? 0.0 : stair->rise_m / stair->run_m * d - kUndersideDepthM;
        return d > margin && d < stairLength(*stair) + margin && std::abs(l) < stair->width_m / 2 - margin &&
               r.z() > bottom - margin && r.z() < stairTop(*stair, d) - margin;
      }
    }
    return false;
  }
};

/// Axis-aligned bounds of the box spanned by `origin + a*u + b*v + c*w`, a, b, c in [0, 1].
Eigen::AlignedBox3d spanAabb(const Vec3& origin, const Vec3& u, const Vec3& v, const Vec3& w) {
  Eigen::AlignedBox3d bb;
  for (int i = 0; i < 8; ++i) bb.extend(origin + (i & 1) * u + ((i >> 1) & 1) * v + ((i >> 2) & 1) * w);
  return bb;
}

Eigen::AlignedBox3d boxAabb(const OrientedBox& b) {
  const Vec3 ext = b.axes.cwiseAbs() * b.half;
  return Eigen::AlignedBox3d(b.center - ext, b.center + ext);
}

class Sampler {
 public:
  Sampler(const SampleConfig& cfg, std::vector<Eigen::Vector3f>* out) : cfg_(cfg), rng_(cfg.seed), out_(out) {}

  std::vector<Solid> solids;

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

 private:
  void emit(int source, const Vec3& p) {
    for (std::size_t s = 0; s < solids.size(); ++s) {
      if (static_cast<int>(s) != source && solids[s].contains(p, 0.002)) return;
    }
    const Vec3 q = p + cfg_.noise_m * Vec3(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
    out_->emplace_back(q.cast<float>());
  }

  SampleConfig cfg_;
  Random rng_;
  std::vector<Eigen::Vector3f>* out_;
};

}  // namespace

Status sampleScene(const Scene& scene, const SampleConfig& config, std::vector<Eigen::Vector3f>* points) {
  if (!(config.density_per_m2 > 0.0) || !std::isfinite(config.density_per_m2)) {
    return Status(StatusCode::kInvalidArgument, "density must be a finite number > 0 points/m^2");
  }
  if (!(config.noise_m >= 0.0) || !std::isfinite(config.noise_m)) {
    return Status(StatusCode::kInvalidArgument, "noise must be a finite number >= 0 m");
  }
  points->clear();
  Sampler sampler(config, points);
  std::vector<Solid>& solids = sampler.solids;

  // One solid per element, in a fixed order; each element's points skip its own solid.
  for (const SlabSpec& s : scene.slabs) {
    Solid solid;
    solid.type = Solid::Type::kPrism;
    solid.slab = &s;
    for (const Vec2& v : s.polygon) {
      solid.aabb.extend(Vec3(v.x(), v.y(), s.z_m));
      solid.aabb.extend(Vec3(v.x(), v.y(), s.z_m - s.thickness_m));
    }
    solids.push_back(solid);
  }
  for (const RampSpec& r : scene.ramps) {
    Solid solid;
    solid.type = Solid::Type::kRamp;
    solid.ramp = &r;
    const Vec3 d = yawDir(r.yaw_deg), l = lateralDir(r.yaw_deg);
    solid.aabb = spanAabb(r.start - l * r.width_m / 2, d * r.run_m, l * r.width_m, Vec3::UnitZ() * r.rise_m);
    solids.push_back(solid);
  }
  for (const StairSpec& st : scene.stairs) {
    Solid solid;
    solid.type = Solid::Type::kStair;
    solid.stair = &st;
    const Vec3 d = yawDir(st.yaw_deg), l = lateralDir(st.yaw_deg);
    solid.rests = restsOnSlab(scene, st.start, st.start + d * stairLength(st) / 2);
    solid.aabb = spanAabb(st.start - l * st.width_m / 2 - Vec3::UnitZ() * kUndersideDepthM, d * stairLength(st),
                          l * st.width_m, Vec3::UnitZ() * (st.steps * st.rise_m + kUndersideDepthM));
    solids.push_back(solid);
  }
  std::vector<std::pair<std::size_t, OrientedBox>> boxes;  // solid index, box
  auto addBox = [&](const OrientedBox& b) {
    boxes.emplace_back(solids.size(), b);
    solids.push_back(Solid{});
    solids.back().box = b;
  };
  for (const StairSpec& st : scene.stairs) {
    for (const OrientedBox& b : handrailBoxes(st)) addBox(b);
  }
  for (const WallSpec& w : scene.walls) addBox(wallBox(w));
  for (const BoxSpec& bs : scene.boxes) addBox(boxOf(bs));
  for (Solid& s : solids) {
    if (s.type == Solid::Type::kBox) s.aabb = boxAabb(s.box);
  }

  int source = 0;
  for (const SlabSpec& s : scene.slabs) {
    Eigen::AlignedBox2d bb;
    for (const Vec2& v : s.polygon) bb.extend(v);
    const Vec2 size = bb.sizes();
    const Vec3 o(bb.min().x(), bb.min().y(), s.z_m);
    const Vec3 u(size.x(), 0, 0), v(0, size.y(), 0);
    auto inside = [&](double a, double b) { return pointInPolygon(s.polygon, bb.min() + Vec2(a * size.x(), b * size.y())); };
    sampler.region(source, o, u, v, inside);                                        // top
    sampler.region(source, o - Vec3(0, 0, s.thickness_m), u, v, inside);            // underside
    for (std::size_t i = 0; i < s.polygon.size(); ++i) {                           // edges
      const Vec2& a = s.polygon[i];
      const Vec2& b = s.polygon[(i + 1) % s.polygon.size()];
      sampler.rect(source, Vec3(a.x(), a.y(), s.z_m - s.thickness_m), Vec3(b.x() - a.x(), b.y() - a.y(), 0),
                   Vec3(0, 0, s.thickness_m));
    }
    ++source;
  }
  // Solid elements also get a bottom face 1 cm below their foot: inside the slab they stand
  // on (so dropped), visible where they span a void (the underside of an upper flight).
  const Vec3 z = Vec3::UnitZ();
  const Vec3 below = -0.01 * z;
  for (const RampSpec& r : scene.ramps) {
    const Vec3 d = yawDir(r.yaw_deg), l = lateralDir(r.yaw_deg);
    const Vec3 left = r.start - l * r.width_m / 2, across = l * r.width_m;
    sampler.rect(source, left, d * r.run_m + z * r.rise_m, across);                // top
    sampler.rect(source, left + d * r.run_m, z * r.rise_m, across);                // back
    sampler.rect(source, left + below, d * r.run_m, across);                       // bottom
    for (const Vec3& side : {Vec3(left), Vec3(left + across)}) {                               // sides
      sampler.region(source, side, d * r.run_m, z * r.rise_m, [](double a, double b) { return b < a; });
    }
    ++source;
  }
  for (const StairSpec& st : scene.stairs) {
    const Vec3 d = yawDir(st.yaw_deg), l = lateralDir(st.yaw_deg);
    const Vec3 left = st.start - l * st.width_m / 2, across = l * st.width_m;
    for (int k = 0; k < st.steps - 1; ++k) {  // treads
      sampler.rect(source, left + d * (k * st.run_m) + z * ((k + 1) * st.rise_m), d * st.run_m, across);
    }
    for (int k = 0; k < st.steps; ++k) {  // risers
      sampler.rect(source, left + d * (k * st.run_m) + z * (k * st.rise_m), z * st.rise_m, across);
    }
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
  for (const auto& [index, b] : boxes) sampler.box(static_cast<int>(index), b);
  if (points->empty()) return Status(StatusCode::kEmptyInput, "scene '" + scene.name + "' produced no points");
  return Status::Ok();
}

}  // namespace planemap::scenes
