// Stage "level": which way is up. A scan need not be levelled (a hand-held SLAM map is often
// a degree or more off gravity), but every later stage measures inclination from up, so up
// is estimated before them: buildings are dominated by level surfaces (floors, ceilings, slab
// tops, treads). Region growing does not depend on the frame, so its large segments' planes
// are fitted, and of those within search_deg of the cloud's z, the direction shared (within
// refine_deg) by the most points, averaged over them, is up. The cloud is then rotated so that up is z (and moved near the origin when it lies
// far from it, for float precision); the pipeline compiles in that frame and hands the map
// back in the cloud's own frame, with up recorded.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

constexpr double kDeg = M_PI / 180.0;

bool parseUp(const std::string& text, Vec3* up) {
  Vec3 v = Vec3::Zero();
  if (!parseVec3(text, &v) || v.norm() < 1e-9) return false;
  *up = v.normalized();
  return true;
}

}  // namespace

Status checkGravityConfig(const GravityConfig& config) {
  Vec3 up = Vec3::UnitZ();
  if (config.up != "auto" && !parseUp(config.up, &up)) {
    return Status(StatusCode::kInvalidArgument, "config gravity.up = '" + config.up +
                                                    "' is neither 'auto' nor three numbers 'x,y,z' (e.g. 0,0,1)");
  }
  if (config.up != "auto" && up.z() < std::cos(60.0 * kDeg)) {
    return Status(StatusCode::kInvalidArgument, "config gravity.up = '" + config.up +
                                                    "' is more than 60 deg from the cloud's z axis; give the cloud's up, e.g. 0,0,1");
  }
  return Status::Ok();
}

Status levelCloud(const GravityConfig& config, const Segments& segments, AnalysedCloud* cloud, LevelFrame* out) {
  Status s = checkGravityConfig(config);
  if (!s.ok()) return s;
  Vec3 up = Vec3::UnitZ();
  out->estimated = false;
  if (config.up != "auto") {
    parseUp(config.up, &up);
  } else {
    // Every large segment's plane (PCA of its points, up-facing) within search_deg of z.
    struct Candidate {
      Vec3 normal;
      double weight;
    };
    std::vector<Candidate> level;
    const double cos_search = std::cos(config.search_deg * kDeg);
    for (const std::vector<int>& cluster : segments.clusters) {
      if (static_cast<int>(cluster.size()) < config.min_segment_points) continue;
      Vec3 mean = Vec3::Zero();
      for (int i : cluster) mean += cloud->points[static_cast<std::size_t>(i)].cast<double>();
      mean /= static_cast<double>(cluster.size());
      Mat3 cov = Mat3::Zero();
      for (int i : cluster) {
        const Vec3 d = cloud->points[static_cast<std::size_t>(i)].cast<double>() - mean;
        cov += d * d.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
      Vec3 n = eig.eigenvectors().col(0);
      if (n.z() < 0.0) n = -n;
      if (n.z() >= cos_search) level.push_back({n, static_cast<double>(cluster.size())});
    }
    // The direction most of them share: the candidate with the most weight within refine_deg,
    // then the weighted mean of those.
    const double cos_refine = std::cos(config.refine_deg * kDeg);
    double best = 0.0;
    for (const Candidate& c : level) {
      double w = 0.0;
      for (const Candidate& o : level) w += c.normal.dot(o.normal) >= cos_refine ? o.weight : 0.0;
      if (w > best) best = w, up = c.normal;
    }
    if (best > 0.0) {
      for (int round = 0; round < 2; ++round) {
        Vec3 sum = Vec3::Zero();
        for (const Candidate& o : level) {
          if (o.normal.dot(up) >= cos_refine) sum += o.weight * o.normal;
        }
        up = sum.normalized();
      }
      out->estimated = true;
    }
  }
  out->tilt_deg = std::acos(std::min(1.0, up.z())) / kDeg;
  // Below the estimate's own accuracy a rotation would only add rounding: keep the cloud's z.
  if (out->tilt_deg < config.min_tilt_deg) up = Vec3::UnitZ();
  out->up = up;
  // Far from the origin, work near it: the points' float coordinates lose precision.
  Vec3 centre = Vec3::Zero();
  for (const Point3f& p : cloud->points) centre += p.cast<double>();
  centre /= static_cast<double>(std::max<std::size_t>(1, cloud->points.size()));
  const Vec3 origin = centre.norm() > config.recentre_beyond_m ? Vec3(centre.array().round().matrix()) : Vec3::Zero();
  Isometry3 cloud_from_level = Isometry3::Identity();
  cloud_from_level.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), up).toRotationMatrix();
  cloud_from_level.translation() = origin;
  out->cloud_from_level = cloud_from_level;
  if (cloud_from_level.isApprox(Isometry3::Identity(), 0.0)) return Status::Ok();
  const Isometry3 level_from_cloud = cloud_from_level.inverse();
  const Mat3 R = level_from_cloud.linear();
  for (Point3f& p : cloud->points) p = (level_from_cloud * p.cast<double>()).cast<float>();
  for (Point3f& n : cloud->normals) {
    Vec3 m = R * n.cast<double>();
    if (m.z() < 0.0) m = -m;  // still up-facing in the levelled frame
    n = m.cast<float>();
  }
  return Status::Ok();
}

void mapToCloudFrame(const LevelFrame& frame, Map* map) {
  map->meta.up = frame.up;
  const Isometry3& T = frame.cloud_from_level;
  if (T.isApprox(Isometry3::Identity(), 0.0)) return;
  for (Plane& p : map->planes) p.world_from_plane = T * p.world_from_plane;
  for (Connection& c : map->connections) {
    c.endpoint0 = T * c.endpoint0;
    c.endpoint1 = T * c.endpoint1;
  }
  for (GraphVertex& v : map->vertices) v.position = T * v.position;
}

}  // namespace planemap::compiler
