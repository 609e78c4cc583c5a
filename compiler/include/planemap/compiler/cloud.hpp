#pragma once
// Plain data passed between the compiler's stages: clouds, normals, segments, planes.
#include <Eigen/Core>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/types.hpp"

namespace planemap::compiler {

using Point3f = Eigen::Vector3f;
using PointList = std::vector<Point3f, Eigen::aligned_allocator<Point3f>>;

/// A point cloud in world coordinates (z up, metres).
struct PointCloud {
  PointList points;
};

/// A downsampled, filtered cloud with unit normals (oriented with +z where possible)
/// and surface curvature per point.
struct AnalysedCloud {
  PointList points;
  PointList normals;
  std::vector<float> curvature;
  /// k nearest neighbours of every point, nearest first, itself included (k =
  /// neighbours_per_point): computed once in preanalyse, reused by region growing.
  std::vector<int> neighbours;
  int neighbours_per_point = 0;
};

/// Region-growing output: clusters of point indices into AnalysedCloud::points.
struct Segments {
  std::vector<std::vector<int>> clusters;
};

/// A fitted planar segment.
struct PlaneCandidate {
  std::vector<int> indices;     ///< points of the plane (into AnalysedCloud::points)
  Vec3 normal = Vec3::UnitZ();  ///< unit; upward for traversable planes
  Vec3 centroid = Vec3::Zero();
  double inclination_rad = 0.0;
  double rms_m = 0.0;  ///< RMS distance of the points to the plane
  PlaneKind kind = PlaneKind::kFloor;
  /// Non-zero: refits keep this normal and only move the plane to the points' centroid (a
  /// flight whose inclination was fitted through its treads' centres).
  Vec3 fixed_normal = Vec3::Zero();
  double offset() const { return normal.dot(centroid); }
};

/// Classification output.
struct ClassifiedPlanes {
  std::vector<PlaneCandidate> traversable;
  std::vector<PlaneCandidate> vertical;
  std::vector<int> clutter;  ///< points in no plane, steep-but-not-vertical planes or small segments
};

/// Obstacle points for the grids: loose clutter points, and the densified alpha-shape
/// boundaries of vertical planes (which start at the floor a wall stands on).
struct ObstaclePoints {
  PointList loose;
  PointList edges;
  std::size_t size() const { return loose.size() + edges.size(); }
};

/// A traversable plane placed in its own frame, with its projected points and boundary.
struct PlaneGeometry {
  PlaneKind kind = PlaneKind::kFloor;
  double inclination_rad = 0.0;
  Isometry3 world_from_plane = Isometry3::Identity();
  Vec2List points2d;  ///< the plane's points in its frame (x, y)
  Vec2List polygon;   ///< expanded convex boundary, counter-clockwise
};

}  // namespace planemap::compiler
