// Stage 1 (PreAnalyse): voxel downsampling (PCL), statistical outlier removal and normals.
// Two k-nearest-neighbour passes (PCL k-d tree, two threads): one on the downsampled cloud for
// outlier removal, one on the filtered cloud whose lists give the normals and are kept for
// region growing, so no later stage searches again.
#include <pcl/common/common.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <algorithm>
#include <cmath>
#include <thread>

#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/// k nearest neighbours of every point (itself first), row-major n x k, on `threads` threads.
std::vector<int> nearestNeighbours(const Cloud::ConstPtr& cloud, int k, std::vector<float>* sq_dist) {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  const std::size_t n = cloud->points.size();
  const std::size_t kk = static_cast<std::size_t>(k);
  std::vector<int> out(n * kk, -1);
  if (sq_dist) sq_dist->assign(n * kk, 0.0f);
  auto work = [&](std::size_t begin, std::size_t end) {
    pcl::Indices idx;
    std::vector<float> d;
    for (std::size_t i = begin; i < end; ++i) {
      const int found = tree.nearestKSearch(cloud->points[i], k, idx, d);
      for (int j = 0; j < k; ++j) {
        const std::size_t slot = i * kk + static_cast<std::size_t>(j);
        out[slot] = j < found ? idx[static_cast<std::size_t>(j)] : static_cast<int>(i);
        if (sq_dist) (*sq_dist)[slot] = j < found ? d[static_cast<std::size_t>(j)] : 0.0f;
      }
    }
  };
  std::thread helper(work, 0, n / 2);
  work(n / 2, n);
  helper.join();
  return out;
}

/// PCL's voxel grid, in tiles of whole voxels where the cloud spans more voxels than its
/// 32-bit voxel index holds (a campus at 5 cm): the voxels are the same as one grid's; tiles
/// in order of x, then y.
void voxelDownsample(const Cloud::Ptr& cloud, float leaf, Cloud* out) {
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(*cloud, lo, hi);
  const Eigen::Array4d cells = ((hi - lo).cast<double>() / leaf).array() + 1.0;
  constexpr double kMaxVoxels = 1.5e9;  // below PCL's limit of 2^31 - 1, with room for rounding
  pcl::VoxelGrid<pcl::PointXYZ> voxel;
  voxel.setLeafSize(leaf, leaf, leaf);
  if (cells[0] * cells[1] * cells[2] <= kMaxVoxels) {
    voxel.setInputCloud(cloud);
    voxel.filter(*out);
    return;
  }
  // Square tiles in x and y, as large as the voxel budget allows with the whole height.
  const long side = std::max(1L, static_cast<long>(std::sqrt(kMaxVoxels / cells[2])) - 2);
  const long x0 = static_cast<long>(std::floor(lo.x() / leaf)), y0 = static_cast<long>(std::floor(lo.y() / leaf));
  const long nx = static_cast<long>(cells[0]) / side + 1, ny = static_cast<long>(cells[1]) / side + 1;
  std::vector<Cloud::Ptr> tiles(static_cast<std::size_t>(nx * ny));
  for (const pcl::PointXYZ& p : cloud->points) {
    const long tx = std::clamp((static_cast<long>(std::floor(p.x / leaf)) - x0) / side, 0L, nx - 1);
    const long ty = std::clamp((static_cast<long>(std::floor(p.y / leaf)) - y0) / side, 0L, ny - 1);
    Cloud::Ptr& t = tiles[static_cast<std::size_t>(tx * ny + ty)];
    if (!t) t = pcl::make_shared<Cloud>();
    t->points.push_back(p);
  }
  out->points.clear();
  for (Cloud::Ptr& tile : tiles) {
    if (!tile) continue;
    tile->width = static_cast<std::uint32_t>(tile->points.size());
    tile->height = 1;
    Cloud down;
    voxel.setInputCloud(tile);
    voxel.filter(down);
    out->points.insert(out->points.end(), down.points.begin(), down.points.end());
    tile.reset();
  }
  out->width = static_cast<std::uint32_t>(out->points.size());
  out->height = 1;
}

}  // namespace

Status preanalyse(const PointCloud& in, const PreanalyseConfig& config, AnalysedCloud* out) {
  if (in.points.empty()) return Status(StatusCode::kEmptyInput, "preanalyse: the cloud is empty");
  auto cloud = pcl::make_shared<Cloud>();
  cloud->points.reserve(in.points.size());
  for (const Point3f& p : in.points) cloud->points.emplace_back(p.x(), p.y(), p.z());
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  cloud->height = 1;

  auto down = pcl::make_shared<Cloud>();
  voxelDownsample(cloud, static_cast<float>(config.voxel_size_m), down.get());
  cloud.reset();

  // Statistical outlier removal: mean distance to the k nearest, beyond mean + s * stddev.
  auto kept = pcl::make_shared<Cloud>();
  if (config.outlier_neighbours > 0 && down->points.size() > static_cast<std::size_t>(config.outlier_neighbours + 1)) {
    const int k = config.outlier_neighbours + 1;  // itself included
    std::vector<float> d2;
    nearestNeighbours(down, k, &d2);
    const std::size_t n = down->points.size();
    std::vector<double> mean(n);
    double sum = 0.0, sum2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double m = 0.0;
      for (int j = 1; j < k; ++j) m += std::sqrt(d2[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(j)]);
      mean[i] = m / (k - 1);
      sum += mean[i];
      sum2 += mean[i] * mean[i];
    }
    const double mu = sum / static_cast<double>(n);
    const double sigma = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mu * mu));
    const double limit = mu + config.outlier_stddev * sigma;
    kept->points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (mean[i] <= limit) kept->points.push_back(down->points[i]);
    }
  } else {
    kept = down;
  }
  kept->width = static_cast<std::uint32_t>(kept->points.size());
  kept->height = 1;
  if (kept->points.size() < static_cast<std::size_t>(std::max(10, config.graph_neighbours + 1))) {
    return Status(StatusCode::kEmptyInput, "preanalyse: fewer than " + std::to_string(std::max(10, config.graph_neighbours + 1)) +
                                               " points left after filtering");
  }

  // One neighbour pass: normals from the first normal_neighbours, all kept for region growing.
  const int k = config.graph_neighbours;
  std::vector<int> nn = nearestNeighbours(kept, k, nullptr);
  const std::size_t n = kept->points.size();
  out->points.resize(n);
  out->normals.resize(n);
  out->curvature.resize(n);
  for (std::size_t i = 0; i < n; ++i) out->points[i] = Point3f(kept->points[i].x, kept->points[i].y, kept->points[i].z);
  auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      const int* row = nn.data() + i * static_cast<std::size_t>(k);
      for (int j = 0; j < config.normal_neighbours; ++j) mean += out->points[static_cast<std::size_t>(row[j])].cast<double>();
      mean /= config.normal_neighbours;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int j = 0; j < config.normal_neighbours; ++j) {
        const Eigen::Vector3d d = out->points[static_cast<std::size_t>(row[j])].cast<double>() - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      Eigen::Vector3d normal = eig.eigenvectors().col(0);
      if (normal.z() < 0.0) normal = -normal;  // up-facing where it matters (near-horizontal planes)
      const double total = eig.eigenvalues().sum();
      out->normals[i] = normal.cast<float>();
      out->curvature[i] = total > 0.0 ? static_cast<float>(eig.eigenvalues()(0) / total) : 0.0f;
    }
  };
  std::thread helper(work, 0, n / 2);
  work(n / 2, n);
  helper.join();
  out->neighbours = std::move(nn);
  out->neighbours_per_point = k;
  return Status::Ok();
}

}  // namespace planemap::compiler
