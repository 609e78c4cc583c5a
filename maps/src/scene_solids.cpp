#include "scene_solids.hpp"

#include <algorithm>
#include <cmath>

#include "planemap/common/geometry.hpp"

namespace planemap::scenes {
namespace {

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

double distanceToRing(const Vec2List& ring, const Vec2& p) {
  double d = 1e300;
  for (std::size_t i = 0; i < ring.size(); ++i) d = std::min(d, distanceToSegment(p, ring[i], ring[(i + 1) % ring.size()]));
  return d;
}

}  // namespace

bool slabCovers(const SlabSpec& slab, const Vec2& xy) {
  if (!pointInPolygon(slab.polygon, xy)) return false;
  for (const Vec2List& hole : slab.holes) {
    if (pointInPolygon(hole, xy)) return false;
  }
  return true;
}

double slabArea(const SlabSpec& slab) {
  double a = std::abs(signedArea(slab.polygon));
  for (const Vec2List& hole : slab.holes) a -= std::abs(signedArea(hole));
  return a;
}

bool Solid::contains(const Vec3& p, double margin) const {
  if (margin >= 0.0 ? !aabb.contains(p) : aabb.exteriorDistance(p) > -margin) return false;
  switch (type) {
    case Type::kBox: {
      const Vec3 q = box.axes.transpose() * (p - box.center);
      return (q.cwiseAbs().array() < box.half.array() - margin).all();
    }
    case Type::kPrism: {
      if (!(p.z() < slab->z_m - margin && p.z() > slab->z_m - slab->thickness_m + margin)) return false;
      const Vec2 xy = p.head<2>();
      if (slabCovers(*slab, xy)) return true;
      if (margin >= 0.0) return false;
      // Grown: also within -margin of an edge of the outline or of a hole.
      if (distanceToRing(slab->polygon, xy) <= -margin) return true;
      for (const Vec2List& hole : slab->holes) {
        if (distanceToRing(hole, xy) <= -margin) return true;
      }
      return false;
    }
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
      // The steps' top is a staircase, rising with d: grown, take it where it is highest.
      const double top = stairTop(*stair, margin >= 0.0 ? d : d - margin);
      const double grown_bottom = margin >= 0.0 ? bottom : bottom + stair->rise_m / stair->run_m * margin;
      return d > margin && d < stairLength(*stair) + margin && std::abs(l) < stair->width_m / 2 - margin &&
             r.z() > grown_bottom - margin && r.z() < top - margin;
    }
  }
  return false;
}

std::vector<Solid> sceneSolids(const Scene& scene, std::vector<std::pair<std::size_t, OrientedBox>>* box_solids) {
  std::vector<Solid> solids;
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
  box_solids->clear();
  auto addBox = [&](const OrientedBox& b) {
    box_solids->emplace_back(solids.size(), b);
    Solid solid;
    solid.box = b;
    solid.aabb = boxAabb(b);
    solids.push_back(solid);
  };
  for (const StairSpec& st : scene.stairs) {
    for (const OrientedBox& b : handrailBoxes(st)) addBox(b);
  }
  for (const WallSpec& w : scene.walls) addBox(wallBox(w));
  for (const BoxSpec& bs : scene.boxes) addBox(boxOf(bs));
  return solids;
}

SolidGrid::SolidGrid(const std::vector<Solid>& solids, double cell_m) : cell_m_(cell_m) {
  for (const Solid& s : solids) bounds_.extend(s.aabb);
  if (bounds_.isEmpty()) return;
  bounds_.min().array() -= cell_m;
  bounds_.max().array() += cell_m;
  const Eigen::Array3d size = bounds_.sizes().array() / cell_m;
  dims_ = size.ceil().cast<int>().max(1).matrix();
  cells_.resize(static_cast<std::size_t>(dims_.prod()));
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const Eigen::Vector3i lo = ((solids[i].aabb.min() - bounds_.min()) / cell_m).array().floor().cast<int>().max(0).matrix();
    const Eigen::Vector3i hi = ((solids[i].aabb.max() - bounds_.min()) / cell_m).array().floor().cast<int>().matrix();
    for (int z = lo.z(); z <= std::min(hi.z(), dims_.z() - 1); ++z)
      for (int y = lo.y(); y <= std::min(hi.y(), dims_.y() - 1); ++y)
        for (int x = lo.x(); x <= std::min(hi.x(), dims_.x() - 1); ++x)
          cells_[static_cast<std::size_t>((z * dims_.y() + y) * dims_.x() + x)].push_back(static_cast<int>(i));
  }
}

const std::vector<int>& SolidGrid::near(const Vec3& p) const {
  if (cells_.empty()) return none_;
  const Eigen::Vector3i c = ((p - bounds_.min()) / cell_m_).array().floor().cast<int>().matrix();
  if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return none_;
  return cells_[static_cast<std::size_t>((c.z() * dims_.y() + c.y()) * dims_.x() + c.x())];
}

}  // namespace planemap::scenes
