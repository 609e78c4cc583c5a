#include "scan_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <unordered_map>

namespace planemap::scenes {

OcclusionGrid::OcclusionGrid(const std::vector<Solid>& solids, const SolidGrid& index, double voxel_m)
    : solids_(solids), index_(index), voxel_m_(voxel_m) {
  for (const Solid& s : solids) bounds_.extend(s.aabb);
  if (bounds_.isEmpty()) return;
  bounds_.min().array() -= voxel_m;
  bounds_.max().array() += voxel_m;
  dims_ = (bounds_.sizes().array() / voxel_m).ceil().cast<int>().max(1).matrix();
  const std::size_t n = static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z();
  bits_.assign((n + 63) / 64, 0);
  const double grow = 0.5 * std::sqrt(3.0) * voxel_m;  // a voxel touching a solid has its centre this close
  for (const Solid& s : solids) {
    const Eigen::Vector3i lo = ((s.aabb.min() - bounds_.min()).array() / voxel_m - 1.0).floor().cast<int>().max(0).matrix();
    const Eigen::Vector3i hi =
        ((s.aabb.max() - bounds_.min()).array() / voxel_m + 1.0).floor().cast<int>().min(dims_.array() - 1).matrix();
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Vec3 c = bounds_.min() + voxel_m * Vec3(x + 0.5, y + 0.5, z + 0.5);
          if (!s.contains(c, -grow)) continue;
          const std::size_t i = (static_cast<std::size_t>(z) * dims_.y() + y) * dims_.x() + x;
          bits_[i / 64] |= std::uint64_t{1} << (i % 64);
        }
  }
  block_dims_ = (dims_.array() + kBlock - 1) / kBlock;
  blocks_.assign(static_cast<std::size_t>(block_dims_.prod()), 0);
  for (int z = 0; z < dims_.z(); ++z)
    for (int y = 0; y < dims_.y(); ++y)
      for (int x = 0; x < dims_.x(); ++x) {
        const std::size_t i = (static_cast<std::size_t>(z) * dims_.y() + y) * dims_.x() + x;
        if (!((bits_[i / 64] >> (i % 64)) & 1u)) continue;
        blocks_[static_cast<std::size_t>(((z / kBlock) * block_dims_.y() + y / kBlock) * block_dims_.x() + x / kBlock)] = 1;
      }
}

bool OcclusionGrid::blockOccupied(const Vec3& p) const {
  const Eigen::Vector3i c = ((p - bounds_.min()) / (voxel_m_ * kBlock)).array().floor().cast<int>().matrix();
  if ((c.array() < 0).any() || (c.array() >= block_dims_.array()).any()) return false;
  return blocks_[static_cast<std::size_t>((c.z() * block_dims_.y() + c.y()) * block_dims_.x() + c.x())] != 0;
}

double OcclusionGrid::blockExit(const Vec3& x, const Vec3& u) const {
  const double bs = voxel_m_ * kBlock;
  double exit = 1e300;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(u[i]) < 1e-12) continue;
    const double b = std::floor((x[i] - bounds_.min()[i]) / bs);
    const double boundary = bounds_.min()[i] + (b + (u[i] > 0 ? 1.0 : 0.0)) * bs;
    exit = std::min(exit, (boundary - x[i]) / u[i]);
  }
  return std::max(0.0, exit);
}

bool OcclusionGrid::occupied(const Vec3& p) const {
  const Eigen::Vector3i c = ((p - bounds_.min()) / voxel_m_).array().floor().cast<int>().matrix();
  if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return false;
  const std::size_t i = (static_cast<std::size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x();
  return (bits_[i / 64] >> (i % 64)) & 1u;
}

bool OcclusionGrid::blocked(const Vec3& from, const Vec3& to, double end_gap_m) const {
  const Vec3 d = to - from;
  const double len = d.norm();
  if (len <= end_gap_m) return false;
  const Vec3 u = d / len;
  const double step = 0.5 * voxel_m_;
  for (double t = 0.5 * step; t < len - end_gap_m; t += step) {
    const Vec3 x = from + t * u;
    if (!blockOccupied(x)) {  // skip to where the ray leaves this empty block, on the step lattice
      const double out = t + blockExit(x, u);
      t += std::max(0.0, std::floor((out - t) / step)) * step;
      continue;
    }
    if (!occupied(x)) continue;
    for (int s : index_.near(x)) {
      if (solids_[static_cast<std::size_t>(s)].contains(x, 0.0)) return true;
    }
  }
  return false;
}

std::vector<bool> visiblePoints(const OcclusionGrid& grid, const Vec3List& points, const Vec3List& sensors,
                                double range_m, int max_sensors, int threads, double cell_m) {
  // Points within one cell share what sees them: the cell's first point is asked.
  std::unordered_map<std::int64_t, int> cell_of_key;
  std::vector<int> cell(points.size());
  std::vector<std::size_t> first;  // per cell, its first point
  cell_of_key.reserve(points.size() / 2);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3i c = (points[i] / cell_m).array().floor().cast<int>().matrix();
    const std::int64_t key = (static_cast<std::int64_t>(c.x() & 0x1FFFFF) << 42) |
                             (static_cast<std::int64_t>(c.y() & 0x1FFFFF) << 21) | static_cast<std::int64_t>(c.z() & 0x1FFFFF);
    const auto [it, inserted] = cell_of_key.emplace(key, static_cast<int>(first.size()));
    if (inserted) first.push_back(i);
    cell[i] = it->second;
  }
  std::vector<char> seen(first.size(), 0);
  const double r2 = range_m * range_m;
  auto work = [&](std::size_t begin, std::size_t end) {
    std::vector<std::pair<double, int>> near;
    for (std::size_t c = begin; c < end; ++c) {
      const Vec3& p = points[first[c]];
      near.clear();
      for (std::size_t s = 0; s < sensors.size(); ++s) {
        const double d2 = (sensors[s] - p).squaredNorm();
        if (d2 <= r2) near.emplace_back(d2, static_cast<int>(s));
      }
      const std::size_t k = std::min<std::size_t>(near.size(), static_cast<std::size_t>(max_sensors));
      std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
      for (std::size_t j = 0; j < k && !seen[c]; ++j) {
        seen[c] = grid.blocked(sensors[static_cast<std::size_t>(near[j].second)], p) ? 0 : 1;
      }
    }
  };
  const int n_threads = std::max(1, threads);
  std::vector<std::thread> pool;
  const std::size_t n = first.size();
  const std::size_t chunk = (n + static_cast<std::size_t>(n_threads) - 1) / static_cast<std::size_t>(n_threads);
  for (int t = 1; t < n_threads; ++t) {
    const std::size_t b = std::min(n, static_cast<std::size_t>(t) * chunk);
    pool.emplace_back(work, b, std::min(n, b + chunk));
  }
  work(0, std::min(n, chunk));
  for (std::thread& t : pool) t.join();
  std::vector<bool> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = seen[static_cast<std::size_t>(cell[i])] != 0;
  return out;
}

}  // namespace planemap::scenes
