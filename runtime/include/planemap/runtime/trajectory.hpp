#pragma once
// The MS trajectory (Sec. IV-B of the paper): per segment, quintic polynomials of the yaw θ(t)
// and the arc length s(t); the position follows by integrating ṡ·(cos, sin)(θ − Δθ) in the
// frame of the segment's plane with Simpson's rule. A Trajectory owns copies of the plane
// frames it uses, so it outlives the map and the planner that made it.
#include <vector>

#include <Eigen/Core>

#include "planemap/common/types.hpp"

namespace planemap::runtime {

/// The robot's state at one instant. Angles follow the ZYX (yaw, pitch, roll) convention of
/// the body frame x = heading, z = plane normal: pitch is negative while climbing.
struct State {
  double t = 0.0;             ///< time since the trajectory's start [s]
  int plane = -1;             ///< index into Map::planes
  Vec3 position = Vec3::Zero();  ///< world [m]
  double yaw = 0.0;           ///< world yaw of the heading [rad]
  double pitch = 0.0;         ///< [rad]
  double roll = 0.0;          ///< [rad]
  double heading_in_plane = 0.0;  ///< heading in the plane frame, θ − Δθ [rad]
  double v = 0.0;             ///< forward speed along the plane, ds/dt [m/s]
  double omega = 0.0;         ///< turn rate dθ/dt [rad/s]
  double accel = 0.0;         ///< tangential acceleration d²s/dt² [m/s²]
};

struct TrajectorySegment {
  int plane = -1;
  double t0 = 0.0;        ///< start time [s]
  double duration = 0.0;  ///< [s]
  Eigen::Matrix<double, 6, 1> theta = Eigen::Matrix<double, 6, 1>::Zero();  ///< θ(τ) = Σ c_j τ^j, τ = t − t0 [rad]
  Eigen::Matrix<double, 6, 1> arc = Eigen::Matrix<double, 6, 1>::Zero();    ///< s(τ) = Σ c_j τ^j [m]
  Vec2 start_xy = Vec2::Zero();  ///< position at τ = 0 in the plane frame [m]
  double yaw_offset = 0.0;       ///< Δθ of the plane [rad]
  Isometry3 world_from_plane = Isometry3::Identity();
};

class Trajectory {
 public:
  Trajectory() = default;
  /// `segments` back to back in time; `simpson_intervals` (even) per segment for the position.
  Trajectory(std::vector<TrajectorySegment> segments, int simpson_intervals);

  bool empty() const { return segments_.empty(); }
  double duration() const { return segments_.empty() ? 0.0 : segments_.back().t0 + segments_.back().duration; }
  /// The state at time t (clamped into [0, duration()]); O(log segments), no allocation. The
  /// position is the optimiser's Simpson integral: exact at its even nodes (kept from the
  /// construction), Simpson's rule over the part of a node pair up to t in between.
  State sample(double t) const;
  const std::vector<TrajectorySegment>& segments() const { return segments_; }
  /// Length of the path [m] (∫|v| dt, by the same Simpson rule).
  double length() const;

 private:
  std::vector<TrajectorySegment> segments_;
  int simpson_intervals_ = 8;
  std::vector<Vec2> node_xy_;  ///< per segment, the integral from its start to each even Simpson node
};

/// World yaw, pitch and roll of a robot heading `heading_in_plane` on a plane (ZYX convention).
void planeAttitude(const Isometry3& world_from_plane, double heading_in_plane, double* yaw, double* pitch, double* roll);
/// Δθ of a plane: the world yaw of its x axis [rad].
double planeYawOffset(const Isometry3& world_from_plane);
/// The heading in the plane frame whose world yaw is `world_yaw` (the world direction projected
/// vertically onto the plane).
double headingInPlane(const Isometry3& world_from_plane, double world_yaw);

}  // namespace planemap::runtime
