#include "plane_fit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_set>

#include "planemap/common/geometry.hpp"

namespace planemap::compiler::detail {

void fitPlane(const AnalysedCloud& cloud, PlaneCandidate* plane) {
  Vec3 mean = Vec3::Zero();
  for (int i : plane->indices) mean += cloud.points[static_cast<std::size_t>(i)].cast<double>();
  mean /= static_cast<double>(std::max<std::size_t>(1, plane->indices.size()));
  Mat3 cov = Mat3::Zero();
  for (int i : plane->indices) {
    const Vec3 d = cloud.points[static_cast<std::size_t>(i)].cast<double>() - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(std::max<std::size_t>(1, plane->indices.size()));
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  Vec3 n = eig.eigenvectors().col(0);
  if (n.z() < 0.0 || (n.z() == 0.0 && n.x() < 0.0)) n = -n;
  if (!plane->fixed_normal.isZero()) n = plane->fixed_normal;
  plane->normal = n.normalized();
  plane->centroid = mean;
  plane->rms_m = std::sqrt(std::max(0.0, plane->normal.dot(cov * plane->normal)));
  plane->inclination_rad = inclinationRad(plane->normal);
}

double projectedArea(const AnalysedCloud& cloud, const PlaneCandidate& plane, double cell_m) {
  const Isometry3 T = makePlaneFrame(plane.normal, Vec3::UnitX(), plane.centroid);
  const Isometry3 inv = T.inverse();
  std::unordered_set<std::int64_t> cells;
  for (int i : plane.indices) {
    const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
    cells.insert(cellKey(cellIndex(q.x(), cell_m), cellIndex(q.y(), cell_m), 0));
  }
  return static_cast<double>(cells.size()) * cell_m * cell_m;
}

std::int64_t cellKey(int x, int y, int z) {
  return (static_cast<std::int64_t>(x) & 0x1fffff) | ((static_cast<std::int64_t>(y) & 0x1fffff) << 21) |
         ((static_cast<std::int64_t>(z) & 0x1fffff) << 42);
}

void cellCoords(std::int64_t key, int* x, int* y, int* z) {
  // Each coordinate is a 21-bit two's-complement field: shift it to the top, then back.
  *x = static_cast<int>((key << 43) >> 43);
  *y = static_cast<int>((key << 22) >> 43);
  *z = static_cast<int>((key << 1) >> 43);
}

double heightSpan(const AnalysedCloud& cloud, const std::vector<int>& idx) {
  float lo = 1e30f, hi = -1e30f;
  for (int i : idx) {
    lo = std::min(lo, cloud.points[static_cast<std::size_t>(i)].z());
    hi = std::max(hi, cloud.points[static_cast<std::size_t>(i)].z());
  }
  return idx.empty() ? 0.0 : static_cast<double>(hi - lo);
}

std::vector<std::pair<int, int>> adjacentLabels(const AnalysedCloud& cloud, const std::vector<int>& labels,
                                                double cell_m) {
  std::unordered_map<std::int64_t, std::vector<int>> cells;  // cell -> distinct labels in it
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (labels[i] < 0) continue;
    const Point3f& p = cloud.points[i];
    auto& v = cells[cellKey(cellIndex(p.x(), cell_m), cellIndex(p.y(), cell_m), cellIndex(p.z(), cell_m))];
    if (std::find(v.begin(), v.end(), labels[i]) == v.end()) v.push_back(labels[i]);
  }
  std::unordered_set<std::int64_t> seen;
  std::vector<std::pair<int, int>> pairs;
  auto add = [&](int a, int b) {
    if (a == b) return;
    if (a > b) std::swap(a, b);
    if (seen.insert((static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b)).second) pairs.emplace_back(a, b);
  };
  for (const auto& [key, labs] : cells) {
    int x, y, z;
    cellCoords(key, &x, &y, &z);
    for (std::size_t i = 0; i < labs.size(); ++i) {
      for (std::size_t j = i + 1; j < labs.size(); ++j) add(labs[i], labs[j]);
    }
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (!dx && !dy && !dz) continue;
          const auto it = cells.find(cellKey(x + dx, y + dy, z + dz));
          if (it == cells.end()) continue;
          for (int a : labs) {
            for (int b : it->second) add(a, b);
          }
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

DisjointSets::DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }

int DisjointSets::find(int i) {
  while (parent_[static_cast<std::size_t>(i)] != i) {
    parent_[static_cast<std::size_t>(i)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(i)])];
    i = parent_[static_cast<std::size_t>(i)];
  }
  return i;
}

void DisjointSets::unite(int a, int b) {
  a = find(a);
  b = find(b);
  if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

void absorbPoints(const AnalysedCloud& cloud, double floor_tol_m, double stair_tol_m, int reach_cells,
                  int stair_reach_cells, std::vector<PlaneCandidate>* planes, std::vector<int>* points) {
  if (points->empty() || planes->empty()) return;
  struct Footprint {
    Isometry3 inv;
    std::unordered_set<std::int64_t> cells;
    double tol;
  };
  std::vector<Footprint> prints;
  for (const PlaneCandidate& p : *planes) {
    Footprint f{makePlaneFrame(p.normal, Vec3::UnitX(), p.centroid).inverse(), {},
                p.kind == PlaneKind::kStair ? stair_tol_m : floor_tol_m};
    const int reach = p.kind == PlaneKind::kStair ? stair_reach_cells : reach_cells;
    for (int i : p.indices) {
      const Vec3 q = f.inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
      const int cx = cellIndex(q.x(), kAreaCellM), cy = cellIndex(q.y(), kAreaCellM);
      for (int dx = -reach; dx <= reach; ++dx) {
        for (int dy = -reach; dy <= reach; ++dy) f.cells.insert(cellKey(cx + dx, cy + dy, 0));
      }
    }
    prints.push_back(std::move(f));
  }
  std::vector<int> rest;
  for (int i : *points) {
    const Vec3 x = cloud.points[static_cast<std::size_t>(i)].cast<double>();
    int best = -1;
    double best_h = 1e300;
    for (std::size_t k = 0; k < prints.size(); ++k) {
      const Vec3 q = prints[k].inv * x;
      const double h = std::abs(q.z());
      if (h > prints[k].tol || h >= best_h) continue;
      if (!prints[k].cells.count(cellKey(cellIndex(q.x(), kAreaCellM), cellIndex(q.y(), kAreaCellM), 0))) continue;
      best = static_cast<int>(k);
      best_h = h;
    }
    if (best < 0) rest.push_back(i);
    else (*planes)[static_cast<std::size_t>(best)].indices.push_back(i);
  }
  for (PlaneCandidate& p : *planes) std::sort(p.indices.begin(), p.indices.end());
  points->swap(rest);
}


void absorbClutter(const AnalysedCloud& cloud, double floor_tol_m, double stair_tol_m, int reach_cells,
                   int stair_reach_cells, ClassifiedPlanes* planes) {
  absorbPoints(cloud, floor_tol_m, stair_tol_m, reach_cells, stair_reach_cells, &planes->traversable, &planes->clutter);
}

double fractionOnPlane(const AnalysedCloud& cloud, const PlaneCandidate& plane, const std::vector<int>& idx,
                       double tolerance_m) {
  if (idx.empty()) return 0.0;
  std::size_t on = 0;
  for (int i : idx) {
    on += std::abs(plane.normal.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>()) - plane.offset()) <= tolerance_m ? 1 : 0;
  }
  return static_cast<double>(on) / static_cast<double>(idx.size());
}

void removePointsOf(const std::vector<PlaneCandidate>& planes, std::size_t num_points, std::vector<int>* points) {
  std::vector<bool> taken(num_points, false);
  for (const PlaneCandidate& p : planes) {
    for (int i : p.indices) taken[static_cast<std::size_t>(i)] = true;
  }
  std::vector<int> rest;
  for (int i : *points) {
    if (!taken[static_cast<std::size_t>(i)]) rest.push_back(i);
  }
  points->swap(rest);
}

double minorHorizontalExtent(const AnalysedCloud& cloud, const std::vector<int>& idx) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i : idx) mean += cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>();
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int i : idx) {
    const Eigen::Vector2d d = cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d minor = eig.eigenvectors().col(0);
  double lo = 1e300, hi = -1e300;
  for (int i : idx) {
    const double s = minor.dot(cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>());
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return hi - lo;
}

double heightStdDev(const AnalysedCloud& cloud, const std::vector<int>& idx) {
  if (idx.empty()) return 0.0;
  double sum = 0.0, sum2 = 0.0;
  for (int i : idx) {
    const double z = cloud.points[static_cast<std::size_t>(i)].z();
    sum += z, sum2 += z * z;
  }
  const double n = static_cast<double>(idx.size()), mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

double medianSpacing(const AnalysedCloud& cloud) {
  const int k = cloud.neighbours_per_point;
  if (k < 2 || cloud.points.empty()) return 0.0;
  std::vector<double> d;
  for (std::size_t i = 0; i < cloud.points.size(); i += 16) {
    const int j = cloud.neighbours[i * static_cast<std::size_t>(k) + 1];
    if (j >= 0) d.push_back((cloud.points[static_cast<std::size_t>(j)] - cloud.points[i]).norm());
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace planemap::compiler::detail
