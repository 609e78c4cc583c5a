#pragma once
// What a scanner sees: a point is visible from a sensor position when it is in range and no
// solid lies on the segment between them. A voxel grid of the solids (grown by half a voxel's
// diagonal) says where a ray may touch one; there the solids near the ray are tested exactly.
#include <cstdint>
#include <vector>

#include "scene_solids.hpp"

namespace planemap::scenes {

class OcclusionGrid {
 public:
  OcclusionGrid(const std::vector<Solid>& solids, const SolidGrid& index, double voxel_m = 0.1);
  /// True if a solid lies strictly between `from` and `to` (the last `end_gap_m` before `to`,
  /// where `to` meets its own surface, is not tested).
  bool blocked(const Vec3& from, const Vec3& to, double end_gap_m = 0.03) const;

 private:
  bool occupied(const Vec3& p) const;
  /// Blocks of kBlock^3 voxels, set where any voxel is: a ray crosses empty ones in one step.
  bool blockOccupied(const Vec3& p) const;
  /// Where the ray x + s u leaves x's block: the s of the exit.
  double blockExit(const Vec3& x, const Vec3& u) const;
  static constexpr int kBlock = 8;

  const std::vector<Solid>& solids_;
  const SolidGrid& index_;
  double voxel_m_;
  Eigen::AlignedBox3d bounds_;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint64_t> bits_;
  Eigen::Vector3i block_dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> blocks_;
};

/// For every point, whether one of the sensor positions within range sees it (the
/// `max_sensors` nearest are asked, nearest first). Points in one cell of `cell_m` share the
/// answer for the cell's first point. Runs on `threads` threads; the result does not depend
/// on their number.
std::vector<bool> visiblePoints(const OcclusionGrid& grid, const Vec3List& points, const Vec3List& sensors,
                                double range_m, int max_sensors = 12, int threads = 2, double cell_m = 0.1);

}  // namespace planemap::scenes
