// Stage 1 (PreAnalyse): voxel downsampling, statistical outlier removal, normals (PCL).
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/common/common.h>
#include <pcl/point_types.h>

#include <cmath>

#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {

Status preanalyse(const PointCloud& in, const PreanalyseConfig& config, AnalysedCloud* out) {
  if (in.points.empty()) return Status(StatusCode::kEmptyInput, "preanalyse: the cloud is empty");
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->points.reserve(in.points.size());
  for (const Point3f& p : in.points) cloud->points.emplace_back(p.x(), p.y(), p.z());
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  cloud->height = 1;

  // PCL's voxel grid indexes voxels with 32-bit integers: check the extent first.
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(*cloud, lo, hi);
  const Eigen::Array4f cells = ((hi - lo) / static_cast<float>(config.voxel_size_m)).array() + 1.0f;
  if (cells[0] * cells[1] * cells[2] > 2.0e9f) {
    return Status(StatusCode::kInvalidArgument, "preanalyse: cloud extent is too large for voxel_size_m = " +
                                                    std::to_string(config.voxel_size_m));
  }
  auto down = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::VoxelGrid<pcl::PointXYZ> voxel;
  voxel.setInputCloud(cloud);
  const float leaf = static_cast<float>(config.voxel_size_m);
  voxel.setLeafSize(leaf, leaf, leaf);
  voxel.filter(*down);

  auto filtered = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  if (config.outlier_neighbours > 0) {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(down);
    sor.setMeanK(config.outlier_neighbours);
    sor.setStddevMulThresh(config.outlier_stddev);
    sor.filter(*filtered);
  } else {
    filtered = down;
  }
  if (filtered->points.size() < 10) {
    return Status(StatusCode::kEmptyInput, "preanalyse: fewer than 10 points left after filtering");
  }

  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(2);
  ne.setInputCloud(filtered);
  ne.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  ne.setKSearch(config.normal_neighbours);
  ne.compute(normals);

  out->points.clear();
  out->normals.clear();
  out->curvature.clear();
  out->points.reserve(filtered->points.size());
  for (std::size_t i = 0; i < filtered->points.size(); ++i) {
    const pcl::Normal& n = normals.points[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z)) continue;
    Point3f normal(n.normal_x, n.normal_y, n.normal_z);
    if (normal.z() < 0.0f) normal = -normal;  // up-facing where it matters (near-horizontal planes)
    const pcl::PointXYZ& p = filtered->points[i];
    out->points.emplace_back(p.x, p.y, p.z);
    out->normals.push_back(normal);
    out->curvature.push_back(n.curvature);
  }
  return Status::Ok();
}

}  // namespace planemap::compiler
