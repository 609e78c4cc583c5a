// Level layers: floors found again by height among the clutter. On a sparse scan (a few to a
// few tens of points per m^2) each point's k nearest neighbours reach past a slab's thickness,
// so a floor's normals and curvature mix its top with its underside: region growing seeds
// nothing there and the whole storey is clutter. Heights do not blur: in a narrow column the
// floor's points lie within the noise of one height, a wall's spread over metres.
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "plane_fit.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

constexpr double kDeg = M_PI / 180.0;
/// How many heights a group that is no floor is peeled into, at most.
constexpr int kMaxPeels = 4;

/// One layer of a column: a run of clutter points whose sorted heights leave no gap wider
/// than the tolerance.
struct Run {
  std::int64_t cell;
  double z_mean;
  std::vector<int> points;
};

}  // namespace

int recoverLevelLayers(const AnalysedCloud& cloud, const LayerConfig& config, const ClassifyConfig& classify,
                       ClassifiedPlanes* planes) {
  if (planes->clutter.size() < static_cast<std::size_t>(config.min_points)) return 0;
  const double cell = std::max(config.min_cell_m, config.cell_spacings * detail::medianSpacing(cloud));
  const double tol = config.height_tol_m;
  // A run taller than this is a wall, a rail or a riser seen in the column, not a layer.
  const double max_thickness = 3.0 * tol;

  std::unordered_map<std::int64_t, std::vector<int>> columns;
  for (int i : planes->clutter) {
    const Point3f& p = cloud.points[static_cast<std::size_t>(i)];
    columns[detail::cellKey(detail::cellIndex(p.x(), cell), detail::cellIndex(p.y(), cell), 0)].push_back(i);
  }
  std::vector<Run> runs;
  for (auto& [key, idx] : columns) {
    std::sort(idx.begin(), idx.end(), [&](int a, int b) {
      return cloud.points[static_cast<std::size_t>(a)].z() < cloud.points[static_cast<std::size_t>(b)].z();
    });
    std::size_t start = 0;
    for (std::size_t k = 1; k <= idx.size(); ++k) {
      const bool gap = k == idx.size() || cloud.points[static_cast<std::size_t>(idx[k])].z() -
                                                  cloud.points[static_cast<std::size_t>(idx[k - 1])].z() > tol;
      if (!gap) continue;
      const double z0 = cloud.points[static_cast<std::size_t>(idx[start])].z();
      const double z1 = cloud.points[static_cast<std::size_t>(idx[k - 1])].z();
      if (k - start >= 2 && z1 - z0 <= max_thickness) {
        Run r;
        r.cell = key;
        r.points.assign(idx.begin() + static_cast<long>(start), idx.begin() + static_cast<long>(k));
        double sum = 0.0;
        for (int i : r.points) sum += cloud.points[static_cast<std::size_t>(i)].z();
        r.z_mean = sum / static_cast<double>(r.points.size());
        runs.push_back(std::move(r));
      }
      start = k;
    }
  }

  // Join the layers of neighbouring columns at the same height: components of runs, among
  // `subset`, whose columns touch and whose heights differ by at most the tolerance.
  auto components = [&](const std::vector<int>& subset) {
    std::unordered_map<std::int64_t, std::vector<int>> in_cell;  // cell -> runs of the subset
    for (int r : subset) in_cell[runs[static_cast<std::size_t>(r)].cell].push_back(r);
    std::unordered_map<int, int> slot;  // run -> index in subset
    for (std::size_t k = 0; k < subset.size(); ++k) slot[subset[k]] = static_cast<int>(k);
    detail::DisjointSets sets(subset.size());
    for (std::size_t k = 0; k < subset.size(); ++k) {
      const Run& run = runs[static_cast<std::size_t>(subset[k])];
      int cx, cy, cz;
      detail::cellCoords(run.cell, &cx, &cy, &cz);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const auto it = in_cell.find(detail::cellKey(cx + dx, cy + dy, 0));
          if (it == in_cell.end()) continue;
          for (int o : it->second) {
            if (std::abs(runs[static_cast<std::size_t>(o)].z_mean - run.z_mean) <= tol) sets.unite(static_cast<int>(k), slot[o]);
          }
        }
      }
    }
    std::unordered_map<int, std::vector<int>> groups;  // root -> runs
    for (std::size_t k = 0; k < subset.size(); ++k) groups[sets.find(static_cast<int>(k))].push_back(subset[k]);
    // Deterministic order: by each group's first run's first point.
    std::vector<std::vector<int>> ordered;
    for (auto& [root, members] : groups) ordered.push_back(std::move(members));
    std::sort(ordered.begin(), ordered.end(), [&](const std::vector<int>& a, const std::vector<int>& b) {
      return runs[static_cast<std::size_t>(a.front())].points.front() < runs[static_cast<std::size_t>(b.front())].points.front();
    });
    return ordered;
  };
  auto pointCount = [&](const std::vector<int>& members) {
    std::size_t n = 0;
    for (int r : members) n += runs[static_cast<std::size_t>(r)].points.size();
    return n;
  };

  int found = 0;
  std::vector<bool> taken(cloud.points.size(), false);
  // A group becomes a floor if it is large, level and flat enough.
  auto accept = [&](const std::vector<int>& members) {
    if (pointCount(members) < static_cast<std::size_t>(config.min_points)) return false;
    // Two layers of one column can join through different neighbours; each column counts once.
    std::unordered_set<std::int64_t> cells;
    for (int r : members) cells.insert(runs[static_cast<std::size_t>(r)].cell);
    if (static_cast<double>(cells.size()) * cell * cell < classify.min_plane_area_m2) return false;
    PlaneCandidate p;
    for (int r : members) {
      const auto& pts = runs[static_cast<std::size_t>(r)].points;
      p.indices.insert(p.indices.end(), pts.begin(), pts.end());
    }
    std::sort(p.indices.begin(), p.indices.end());
    p.indices.erase(std::unique(p.indices.begin(), p.indices.end()), p.indices.end());
    detail::fitPlane(cloud, &p);
    if (p.inclination_rad > classify.floor_max_deg * kDeg || p.rms_m > classify.max_plane_rms_m) return false;
    if (detail::projectedArea(cloud, p, cell) < classify.min_plane_area_m2) return false;
    if (detail::minorHorizontalExtent(cloud, p.indices) < classify.min_plane_width_m) return false;
    p.kind = PlaneKind::kFloor;
    for (int i : p.indices) taken[static_cast<std::size_t>(i)] = true;
    planes->traversable.push_back(std::move(p));
    ++found;
    return true;
  };
  // A group that is no floor may be two joined through a ladder of a few runs between them: a
  // sparse slab's top and underside through the runs on its edge. Peel it by height: the runs
  // within the tolerance of its most populated height, then the next, each part's components
  // tried on their own.
  auto peel = [&](std::vector<int> rest) {
    for (int round = 0; round < kMaxPeels && pointCount(rest) >= static_cast<std::size_t>(config.min_points); ++round) {
      std::unordered_map<std::int64_t, std::size_t> weight;  // height bin -> points
      for (int r : rest) {
        const Run& run = runs[static_cast<std::size_t>(r)];
        weight[static_cast<std::int64_t>(std::floor(run.z_mean / tol))] += run.points.size();
      }
      std::int64_t best_bin = 0;
      std::size_t best = 0;
      for (const auto& [bin, w] : weight) {
        if (w > best || (w == best && bin < best_bin)) best = w, best_bin = bin;
      }
      const double h = (static_cast<double>(best_bin) + 0.5) * tol;
      std::vector<int> band, others;
      for (int r : rest) (std::abs(runs[static_cast<std::size_t>(r)].z_mean - h) <= tol ? band : others).push_back(r);
      for (const std::vector<int>& part : components(band)) accept(part);
      rest.swap(others);
    }
  };
  std::vector<int> all(runs.size());
  for (std::size_t r = 0; r < runs.size(); ++r) all[r] = static_cast<int>(r);
  for (const std::vector<int>& members : components(all)) {
    if (!accept(members) && pointCount(members) >= 2 * static_cast<std::size_t>(config.min_points)) peel(members);
  }
  if (found > 0) {
    std::vector<int> rest;
    rest.reserve(planes->clutter.size());
    for (int i : planes->clutter) {
      if (!taken[static_cast<std::size_t>(i)]) rest.push_back(i);
    }
    planes->clutter.swap(rest);
  }
  return found;
}

}  // namespace planemap::compiler
