#pragma once
// Eigen aliases used across planemap (in the manner of grid_map's TypeDefs.hpp).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace planemap {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Isometry3 = Eigen::Isometry3d;
using Vec2List = std::vector<Vec2, Eigen::aligned_allocator<Vec2>>;
using Vec3List = std::vector<Vec3, Eigen::aligned_allocator<Vec3>>;

}  // namespace planemap
