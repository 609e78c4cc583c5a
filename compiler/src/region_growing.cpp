// Stage 2 (RegionGrowing): PCL's region growing on the normal map.
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>

#include <algorithm>
#include <cmath>

#include "plane_fit.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

/// PCL's region growing fed with the neighbour lists preanalyse already computed, instead of
/// building a k-d tree and searching every point again.
class SharedNeighbourRegionGrowing : public pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> {
 public:
  SharedNeighbourRegionGrowing(const AnalysedCloud& cloud, int k) : cloud_(cloud), k_(k) {}

 protected:
  bool prepareForSegmentation() override {
    if (input_->points.empty() || !normals_ || normals_->points.size() != input_->points.size()) return false;
    return neighbour_number_ > 0;
  }
  void findPointNeighbours() override {
    const std::size_t n = input_->points.size();
    const std::size_t stride = static_cast<std::size_t>(cloud_.neighbours_per_point);
    point_neighbours_.assign(n, pcl::Indices());
    for (std::size_t i = 0; i < n; ++i) {
      const int* row = cloud_.neighbours.data() + i * stride;
      point_neighbours_[i].assign(row, row + k_);
    }
  }

 private:
  const AnalysedCloud& cloud_;
  int k_;
};

/// Splits a region into layers along its plane normal wherever the points' distances to the
/// plane leave a gap wider than layer_gap_m (a slab's top and underside, stray neighbours).
void splitLayers(const AnalysedCloud& cloud, std::vector<int> idx, const SegmentConfig& config,
                 std::vector<std::vector<int>>* out) {
  PlaneCandidate plane;
  plane.indices = idx;
  detail::fitPlane(cloud, &plane);
  std::vector<std::pair<double, int>> dist;
  dist.reserve(idx.size());
  for (int i : idx) dist.emplace_back(plane.normal.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>()), i);
  std::sort(dist.begin(), dist.end());
  std::size_t begin = 0;
  for (std::size_t k = 1; k <= dist.size(); ++k) {
    if (k < dist.size() && dist[k].first - dist[k - 1].first <= config.layer_gap_m) continue;
    if (k - begin >= static_cast<std::size_t>(config.min_cluster_points)) {
      std::vector<int> layer;
      for (std::size_t j = begin; j < k; ++j) layer.push_back(dist[j].second);
      std::sort(layer.begin(), layer.end());
      out->push_back(std::move(layer));
    }
    begin = k;
  }
}

}  // namespace

Status segmentRegions(const AnalysedCloud& in, const SegmentConfig& config, Segments* out) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  cloud->points.reserve(in.points.size());
  normals->points.reserve(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    cloud->points.emplace_back(in.points[i].x(), in.points[i].y(), in.points[i].z());
    normals->points.emplace_back(in.normals[i].x(), in.normals[i].y(), in.normals[i].z(), in.curvature[i]);
  }
  cloud->width = normals->width = static_cast<std::uint32_t>(cloud->points.size());
  cloud->height = normals->height = 1;

  const bool shared = in.neighbours_per_point >= config.neighbours &&
                      in.neighbours.size() == in.points.size() * static_cast<std::size_t>(in.neighbours_per_point);
  SharedNeighbourRegionGrowing shared_rg(in, config.neighbours);
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> own_rg;
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal>& rg = shared ? shared_rg : own_rg;
  rg.setMinClusterSize(config.min_cluster_points);
  rg.setMaxClusterSize(std::numeric_limits<int>::max());
  rg.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  rg.setNumberOfNeighbours(static_cast<unsigned>(config.neighbours));
  rg.setInputCloud(cloud);
  rg.setInputNormals(normals);
  rg.setSmoothnessThreshold(static_cast<float>(config.smoothness_deg * M_PI / 180.0));
  rg.setCurvatureThreshold(static_cast<float>(config.curvature_threshold));
  // Compare each neighbour with the seed's normal, not its own neighbour's: growth cannot creep
  // round the rounded edge of a slab from its top onto its underside.
  rg.setSmoothModeFlag(false);
  // A neighbour off the seed's tangent plane is taken in but does not grow the region further.
  rg.setResidualTestFlag(true);
  rg.setResidualThreshold(static_cast<float>(config.residual_m));
  std::vector<pcl::PointIndices> clusters;
  rg.extract(clusters);

  out->clusters.clear();
  for (const pcl::PointIndices& c : clusters) {
    std::vector<int> idx(c.indices.begin(), c.indices.end());
    splitLayers(in, std::move(idx), config, &out->clusters);
  }
  // Deterministic order: by first point index.
  std::sort(out->clusters.begin(), out->clusters.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) { return a.front() < b.front(); });
  return Status::Ok();
}

}  // namespace planemap::compiler
