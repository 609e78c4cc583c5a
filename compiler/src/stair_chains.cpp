// Stair flights as chains of treads: level patches, the chains and their tread-centre fit.
#include "stair_chains.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "planemap/common/geometry.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler::detail {
namespace {

/// Unites the items of every 2D cell with those of its 8 neighbours (and of the cell itself
/// with `own_cell`) for which `joins(a, b)` holds.
template <typename Joins>
void uniteNeighbours(const std::unordered_map<std::int64_t, std::vector<int>>& cells, bool own_cell,
                     detail::DisjointSets* sets, Joins joins) {
  for (const auto& [key, items] : cells) {
    int x, y, z;
    detail::cellCoords(key, &x, &y, &z);
    for (int d = 0; d < 9; ++d) {
      const auto it = cells.find(cellKey(x + d % 3 - 1, y + d / 3 - 1, 0));
      if (it == cells.end() || (!own_cell && it->first == key)) continue;
      for (int a : items) {
        for (int b : it->second) {
          if (a != b && joins(a, b)) sets->unite(a, b);
        }
      }
    }
  }
}

/// Mean of a tread's points.
Vec3 treadCentre(const AnalysedCloud& cloud, const Tread& tread) {
  Vec3 c = Vec3::Zero();
  for (int i : tread.indices) c += cloud.points[static_cast<std::size_t>(i)].cast<double>();
  return c / static_cast<double>(tread.indices.size());
}

/// The median of `sizes` (the upper one of an even count; 0 if empty).
std::size_t medianOf(std::vector<std::size_t> sizes) {
  if (sizes.empty()) return 0;
  std::nth_element(sizes.begin(), sizes.begin() + static_cast<long>(sizes.size() / 2), sizes.end());
  return sizes[sizes.size() / 2];
}

/// The median number of points of the treads `slots`.
std::size_t medianTreadPoints(const std::vector<Tread>& treads, const std::vector<int>& slots) {
  std::vector<std::size_t> sizes;
  for (int t : slots) sizes.push_back(treads[static_cast<std::size_t>(t)].indices.size());
  return medianOf(std::move(sizes));
}

/// The points of each step of the treads `slots`, from the lowest: treads whose heights lie
/// within half the least riser of each other are one step (region growing and noise split a
/// tread of a sparse scan into patches side by side).
std::vector<std::size_t> stepPoints(const std::vector<Tread>& treads, const std::vector<int>& slots, double min_riser_m) {
  std::vector<std::pair<double, std::size_t>> by_height;
  for (int t : slots) by_height.emplace_back(treads[static_cast<std::size_t>(t)].z, treads[static_cast<std::size_t>(t)].indices.size());
  std::sort(by_height.begin(), by_height.end());
  std::vector<std::size_t> steps;
  for (std::size_t k = 0; k < by_height.size(); ++k) {
    if (k == 0 || by_height[k].first - by_height[k - 1].first > 0.5 * min_riser_m) steps.push_back(0);
    steps.back() += by_height[k].second;
  }
  return steps;
}

/// The normal of the plane through the centres of a flight's treads: their heights against
/// their positions along the ascent, one point per tread (the plane through the middle of every
/// riser). The orthogonal fit of all the points reads the treads' horizontal spread as noise
/// and comes out a degree or two too shallow on short flights.
Vec3 normalThroughTreadCentres(const AnalysedCloud& cloud, const PlaneCandidate& flight, const std::vector<Tread>& treads,
                               const std::vector<int>& slots) {
  const Vec3 ascent = ascentDirection(flight.normal);
  if (ascent.isZero() || slots.size() < 2) return Vec3::Zero();
  const Vec3 up = Vec3::UnitZ();
  const Vec3 run = (ascent - up * ascent.z()).normalized();  // horizontal ascent direction
  double su = 0, sz = 0, suu = 0, suz = 0;
  for (int t : slots) {
    const Vec3 c = treadCentre(cloud, treads[static_cast<std::size_t>(t)]);
    const double u = run.dot(c);
    su += u, sz += c.z(), suu += u * u, suz += u * c.z();
  }
  const double n = static_cast<double>(slots.size());
  const double var = suu - su * su / n;
  if (var < 1e-6) return Vec3::Zero();
  const double slope = (suz - su * sz / n) / var;
  return (up - slope * run).normalized();
}

/// A chain's treads without the small patches beside it: a patch with under a quarter of the
/// median tread's points whose centre lies outside the span, across the flight, of the treads
/// proper (those with more); such patches are noise on the floor at the flight's foot or top,
/// a riser's height from its end treads (two of them widened a flight by a metre). Across is
/// horizontal and square to the line through the centres of the treads proper.
std::vector<int> besideTheFlightDropped(const AnalysedCloud& cloud, const std::vector<Tread>& treads,
                                        const std::vector<int>& members) {
  if (members.size() < 3) return members;
  std::vector<std::size_t> sizes;
  for (int t : members) sizes.push_back(treads[static_cast<std::size_t>(t)].indices.size());
  const std::size_t median = medianTreadPoints(treads, members);
  auto proper = [&](std::size_t k) { return 4 * sizes[k] >= median; };
  std::vector<Eigen::Vector2d> centres;
  for (int t : members) centres.push_back(treadCentre(cloud, treads[static_cast<std::size_t>(t)]).head<2>());
  // The flight's ascent: the median heading from each tread proper to the next one up (a
  // landing patch at an end, off to the side, turns one of these, not the median); the span
  // of the treads proper is square to it.
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < members.size(); ++k) {
    if (proper(k)) order.push_back(k);
  }
  if (order.size() < 3) return members;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return treads[static_cast<std::size_t>(members[a])].z < treads[static_cast<std::size_t>(members[b])].z;
  });
  Eigen::Vector2d overall = centres[order.back()] - centres[order.front()];
  if (overall.norm() < 1e-9) return members;
  overall.normalize();
  std::vector<double> turns;  // each step's heading relative to the overall one
  for (std::size_t k = 1; k < order.size(); ++k) {
    const Eigen::Vector2d d = centres[order[k]] - centres[order[k - 1]];
    if (d.norm() > 1e-9) turns.push_back(std::atan2(overall.x() * d.y() - overall.y() * d.x(), overall.dot(d)));
  }
  if (turns.empty()) return members;
  std::nth_element(turns.begin(), turns.begin() + static_cast<long>(turns.size() / 2), turns.end());
  const double turn = turns[turns.size() / 2];
  const Eigen::Vector2d ascent(std::cos(turn) * overall.x() - std::sin(turn) * overall.y(),
                               std::sin(turn) * overall.x() + std::cos(turn) * overall.y());
  const Eigen::Vector2d across(-ascent.y(), ascent.x());
  double span_lo = 1e300, span_hi = -1e300;
  for (std::size_t k = 0; k < members.size(); ++k) {
    if (!proper(k)) continue;
    for (int i : treads[static_cast<std::size_t>(members[k])].indices) {
      const double a = across.dot(cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>());
      span_lo = std::min(span_lo, a);
      span_hi = std::max(span_hi, a);
    }
  }
  // A patch at the chain's top or bottom, as big as a tread or bigger, whose centre lies a
  // quarter of the flight's width or more off the middle of the treads' centres is a piece of
  // the floor or landing beside the flight's end, not a tread (a tread a scan split in two, or
  // saw only in part, is smaller).
  std::vector<double> across_centres;
  double z_lo = 1e300, z_hi = -1e300;
  for (std::size_t k = 0; k < members.size(); ++k) {
    z_lo = std::min(z_lo, treads[static_cast<std::size_t>(members[k])].z);
    z_hi = std::max(z_hi, treads[static_cast<std::size_t>(members[k])].z);
    if (proper(k)) across_centres.push_back(across.dot(centres[k]));
  }
  std::nth_element(across_centres.begin(), across_centres.begin() + static_cast<long>(across_centres.size() / 2), across_centres.end());
  const double middle = across_centres[across_centres.size() / 2];
  std::vector<int> kept;
  for (std::size_t k = 0; k < members.size(); ++k) {
    const double a = across.dot(centres[k]), z = treads[static_cast<std::size_t>(members[k])].z;
    const bool end_landing = (z == z_lo || z == z_hi) && sizes[k] >= median && std::abs(a - middle) > 0.25 * (span_hi - span_lo);
    if (end_landing) continue;
    if (proper(k) || (a >= span_lo && a <= span_hi)) kept.push_back(members[k]);
  }
  return kept;
}

/// The points a flight's median step holds at least: min_median_tread_points, or on a sparse
/// scan what min_step_area_m2 holds at the density the median nearest-neighbour spacing implies
/// for points scattered at random (P(no neighbour within r) = exp(-density pi r^2) = 1/2; a
/// scan on a regular pattern holds more, so the threshold errs low).
double minStepPoints(const StairConfig& config, double spacing_m) {
  const double density = std::log(2.0) / (M_PI * std::max(1e-6, spacing_m * spacing_m));
  return std::min(static_cast<double>(config.min_median_tread_points), config.min_step_area_m2 * density);
}

/// levelPatches with the height tolerance `tol`; a patch up to twice a tread's depth is split
/// again with half the tolerance while `splits` remain.
void levelPatchesWithin(const AnalysedCloud& cloud, const std::vector<int>& points, const StairConfig& config,
                        double spacing_m, double max_depth_m, double tol, int splits, std::vector<Tread>* patches) {
  // Columns no narrower than the points' spacing, so that neighbouring points of a sparse
  // cloud (a 0.15 m voxel map) fall in neighbouring columns.
  const double cell = std::max(0.1, 1.25 * spacing_m);
  const double min_nz = std::cos(config.tread_normal_deg * kDeg);
  std::map<std::int64_t, std::vector<int>> columns;  // ordered: the same cloud gives the same patches
  for (int i : points) {
    const std::size_t u = static_cast<std::size_t>(i);
    if (std::abs(cloud.normals[u].z()) < min_nz) continue;
    columns[cellKey(cellIndex(cloud.points[u].x(), cell), cellIndex(cloud.points[u].y(), cell), 0)].push_back(i);
  }
  struct Level {
    double z = 0.0;
    std::vector<int> indices;
  };
  std::vector<Level> levels;
  std::unordered_map<std::int64_t, std::vector<int>> column_levels;  // column -> slots in levels
  for (auto& [key, idx] : columns) {
    std::sort(idx.begin(), idx.end(), [&](int a, int b) {
      return cloud.points[static_cast<std::size_t>(a)].z() < cloud.points[static_cast<std::size_t>(b)].z();
    });
    std::size_t first = 0;
    for (std::size_t k = 1; k <= idx.size(); ++k) {
      if (k < idx.size() && cloud.points[static_cast<std::size_t>(idx[k])].z() -
                                    cloud.points[static_cast<std::size_t>(idx[k - 1])].z() <= tol) {
        continue;
      }
      Level level;
      level.indices.assign(idx.begin() + static_cast<long>(first), idx.begin() + static_cast<long>(k));
      for (int i : level.indices) level.z += cloud.points[static_cast<std::size_t>(i)].z();
      level.z /= static_cast<double>(level.indices.size());
      column_levels[key].push_back(static_cast<int>(levels.size()));
      levels.push_back(std::move(level));
      first = k;
    }
  }
  detail::DisjointSets sets(levels.size());
  uniteNeighbours(column_levels, /*own_cell=*/false, &sets, [&](int a, int b) {
    return std::abs(levels[static_cast<std::size_t>(a)].z - levels[static_cast<std::size_t>(b)].z) <= tol;
  });
  std::map<int, std::vector<int>> groups;  // root -> level slots
  for (std::size_t k = 0; k < levels.size(); ++k) groups[sets.find(static_cast<int>(k))].push_back(static_cast<int>(k));
  for (const auto& [root, slots] : groups) {
    PlaneCandidate p;
    for (int s : slots) {
      const auto& idx = levels[static_cast<std::size_t>(s)].indices;
      p.indices.insert(p.indices.end(), idx.begin(), idx.end());
    }
    if (p.indices.size() < 10) continue;
    std::sort(p.indices.begin(), p.indices.end());
    detail::fitPlane(cloud, &p);
    const double depth = minorHorizontalExtent(cloud, p.indices);
    const bool too_deep = depth > max_depth_m;
    // Noise can join a tread and a fringe of a level a small step from it (the top tread of
    // a flight and the underside of the floor it leads onto, 5 cm lower) through a few
    // columns. A patch too deep for a tread is split again with half the tolerance (parts too
    // deep for a tread drop out). Its largest part stands, if the rest (10 or more points)
    // lies at least half that tolerance away on average, when it holds most (70 %) of the
    // patch and the patch is at most twice a tread deep (a tread and a fringe), or when it holds
    // most of the parts a tread deep, at least minStepPoints, and the rest lies a
    // whole tolerance away (a tread and the underside of a floor). (Two levels of similar size a
    // small step apart stay one patch, too deep to be a tread.)
    if (too_deep && splits > 0) {
      std::vector<Tread> parts;
      levelPatchesWithin(cloud, p.indices, config, spacing_m, max_depth_m, 0.5 * tol, splits - 1, &parts);
      std::size_t main = parts.size(), in_parts = 0;
      for (std::size_t k = 0; k < parts.size(); ++k) {
        in_parts += parts[k].indices.size();
        if (main == parts.size() || parts[k].indices.size() > parts[main].indices.size()) main = k;
      }
      if (main == parts.size()) continue;
      const std::size_t n_main = parts[main].indices.size(), rest = p.indices.size() - n_main;
      double rest_z = 0.0;
      for (int i : p.indices) rest_z += cloud.points[static_cast<std::size_t>(i)].z();
      for (int i : parts[main].indices) rest_z -= cloud.points[static_cast<std::size_t>(i)].z();
      const double apart = rest >= 10 ? std::abs(rest_z / static_cast<double>(rest) - parts[main].z) : 0.0;
      const bool with_fringe = depth <= 2.0 * max_depth_m && 10 * n_main >= 7 * p.indices.size() && apart >= 0.5 * tol;
      const bool beside_a_floor = 10 * n_main >= 7 * in_parts && static_cast<double>(n_main) >= minStepPoints(config, spacing_m) && apart >= tol;
      if (with_fringe || beside_a_floor) patches->push_back(std::move(parts[main]));
      continue;
    }
    if (p.inclination_rad > 10.0 * kDeg || too_deep) continue;
    patches->push_back(Tread{std::move(p.indices), p.centroid.z(), -1});
  }
}

}  // namespace

std::vector<Tread> levelPatches(const AnalysedCloud& cloud, const std::vector<int>& points, const StairConfig& config,
                                double spacing_m, double max_depth_m) {
  std::vector<Tread> patches;
  levelPatchesWithin(cloud, points, config, spacing_m, max_depth_m, config.tread_height_tol_m, 1, &patches);
  std::sort(patches.begin(), patches.end(), [](const Tread& a, const Tread& b) { return a.indices[0] < b.indices[0]; });
  return patches;
}

std::vector<PlaneCandidate> flightsFromTreads(const AnalysedCloud& cloud, const StairConfig& config, double spacing_m,
                                              const std::vector<Tread>& treads, std::vector<bool>* used_segment) {
  const double min_step_points = minStepPoints(config, spacing_m);
  const double cell = config.max_tread_gap_m;
  std::unordered_map<std::int64_t, std::vector<int>> grid;  // cell -> tread slots
  for (std::size_t t = 0; t < treads.size(); ++t) {
    for (int i : treads[t].indices) {
      const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
      auto& v = grid[cellKey(cellIndex(q.x(), cell), cellIndex(q.y(), cell), 0)];
      if (v.empty() || v.back() != static_cast<int>(t)) v.push_back(static_cast<int>(t));
    }
  }
  detail::DisjointSets sets(treads.size());
  uniteNeighbours(grid, /*own_cell=*/true, &sets, [&](int a, int b) {
    const double dz = std::abs(treads[static_cast<std::size_t>(a)].z - treads[static_cast<std::size_t>(b)].z);
    return dz >= config.min_riser_m && dz <= config.max_riser_m;
  });
  std::map<int, std::vector<int>> chains;  // root -> tread slots
  for (std::size_t t = 0; t < treads.size(); ++t) chains[sets.find(static_cast<int>(t))].push_back(static_cast<int>(t));
  std::vector<PlaneCandidate> flights;
  auto distinct_heights = [&](const std::vector<int>& slots) {
    return static_cast<int>(stepPoints(treads, slots, config.min_riser_m).size());
  };
  for (const auto& [root, members] : chains) {
    std::vector<int> slots = besideTheFlightDropped(cloud, treads, members);
    PlaneCandidate stair;
    // A tread whose centre lies off the plane of the others (a patch of a landing or of a box
    // beside the flight) leaves the chain, the worst first.
    auto fit = [&](const std::vector<int>& chain, std::size_t skip, PlaneCandidate* plane) {
      plane->indices.clear();
      for (std::size_t k = 0; k < chain.size(); ++k) {
        if (k == skip) continue;
        const auto& idx = treads[static_cast<std::size_t>(chain[k])].indices;
        plane->indices.insert(plane->indices.end(), idx.begin(), idx.end());
      }
      detail::fitPlane(cloud, plane);
    };
    while (slots.size() > 2 && distinct_heights(slots) >= config.min_treads) {
      std::size_t worst = 0;
      double worst_off = -1.0;
      for (std::size_t k = 0; k < slots.size(); ++k) {
        PlaneCandidate others, t;
        fit(slots, k, &others);
        t.indices = treads[static_cast<std::size_t>(slots[k])].indices;
        detail::fitPlane(cloud, &t);
        const double off = std::abs(others.normal.dot(t.centroid) - others.offset());
        if (off > worst_off) worst_off = off, worst = k;
      }
      if (worst_off <= 0.5 * config.max_riser_m) break;
      slots.erase(slots.begin() + static_cast<long>(worst));
    }
    fit(slots, slots.size(), &stair);
    if (distinct_heights(slots) < config.min_treads) continue;
    // Noise on a slab and its underside forms level patches of a dozen points a riser apart;
    // a flight's steps hold many more, or on a sparse scan what a step's area holds.
    if (static_cast<double>(medianOf(stepPoints(treads, slots, config.min_riser_m))) < min_step_points) continue;
    std::sort(stair.indices.begin(), stair.indices.end());
    detail::fitPlane(cloud, &stair);
    stair.kind = PlaneKind::kStair;
    if (stair.inclination_rad > 50.0 * kDeg || stair.inclination_rad < 5.0 * kDeg) continue;  // not a flight after all
    if (stair.rms_m > 0.5 * config.max_riser_m) continue;
    for (int t : slots) {
      const int seg = treads[static_cast<std::size_t>(t)].segment;
      if (seg >= 0) (*used_segment)[static_cast<std::size_t>(seg)] = true;
    }
    stair.fixed_normal = normalThroughTreadCentres(cloud, stair, treads, slots);
    detail::fitPlane(cloud, &stair);
    flights.push_back(std::move(stair));
  }
  return flights;
}

}  // namespace planemap::compiler::detail
