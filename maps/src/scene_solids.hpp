#pragma once
// The solids of a scene (slabs, ramps, stairs, boxes) as point-membership tests, and a coarse
// grid that lists the solids near a point. The sampler drops surface points that lie inside
// another solid, and the scan's visibility pass asks whether a ray passes through one.
#include <Eigen/Geometry>
#include <vector>

#include "scene.hpp"
#include "scene_geometry.hpp"

namespace planemap::scenes {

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

  /// True if p lies inside the solid shrunk by `margin` [m]; a negative margin grows it
  /// (conservatively: every point within -margin of the solid is inside).
  bool contains(const Vec3& p, double margin) const;
};

/// The solids of a scene, one per element, in a fixed order: slabs, ramps, stairs, then the
/// boxes (handrails of each stair, walls, box obstacles). `box_solids` gets the index of each
/// box solid with its box, in that order.
std::vector<Solid> sceneSolids(const Scene& scene, std::vector<std::pair<std::size_t, OrientedBox>>* box_solids);

/// Solids listed by the cells (cell_m on a side) their bounding boxes overlap.
class SolidGrid {
 public:
  SolidGrid(const std::vector<Solid>& solids, double cell_m);
  /// Indices of the solids whose bounding boxes overlap the cell of p (empty outside).
  const std::vector<int>& near(const Vec3& p) const;
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

 private:
  double cell_m_;
  Eigen::AlignedBox3d bounds_;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::vector<int>> cells_;
  std::vector<int> none_;
};

}  // namespace planemap::scenes
