// Stair flights by their shape: a stair-like plane fitted to connected clutter whose points
// scatter about it like a staircase's sawtooth (the merge stage's second way, and the shapes
// stage on sparse scans), and flights continued along their staircase into the clutter.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <random>
#include <unordered_map>
#include <unordered_set>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"
#include "plane_fit.hpp"
#include "stair_sawtooth.hpp"
#include "stair_shapes.hpp"

namespace planemap::compiler {
namespace {

using detail::cellIndex;
using detail::cellKey;
using detail::ClutterScale;
using detail::FlightBox;
using detail::flightBand;
using detail::kAreaCellM;
using detail::kDeg;
using detail::stairsFromClutter;

/// The points' offsets in the plane's frame: along its ascent and along its normal, from its
/// centroid.
std::vector<detail::PlaneOffset> planeOffsets(const AnalysedCloud& cloud, const PlaneCandidate& p, const Vec3& ascent) {
  std::vector<detail::PlaneOffset> offsets;
  offsets.reserve(p.indices.size());
  for (int i : p.indices) {
    const Vec3 d = cloud.points[static_cast<std::size_t>(i)].cast<double>() - p.centroid;
    offsets.push_back({ascent.dot(d), p.normal.dot(d)});
  }
  return offsets;
}

/// The staircase of the config's risers and treads (0.15 m deep or more) that fits a flight's
/// offsets best, the plane turned up to 3 deg and moved up to 2 cm.
detail::SawtoothFit flightSawtooth(const StairConfig& config, const PlaneCandidate& p,
                                   const std::vector<detail::PlaneOffset>& offsets, std::size_t max_points) {
  return detail::fitSawtoothTilted(offsets, p.inclination_rad, config.min_riser_m, config.max_riser_m, 0.15, config.max_tread_depth_m,
                                   0.5 * flightBand(config), 3.0 * kDeg, 1.0 * kDeg, 0.02, 0.02, max_points);
}

/// Keeps the contiguous run of `bin` wide bins along `axis` around the fullest one whose counts
/// reach `fraction` of it.
void trimAlong(const AnalysedCloud& cloud, const Vec3& axis, double fraction, double bin, PlaneCandidate* p) {
  std::map<int, int> counts;
  for (int i : p->indices) {
    counts[cellIndex(axis.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - p->centroid), bin)]++;
  }
  if (counts.empty()) return;
  int peak = counts.begin()->first, best = 0;
  for (const auto& [b, c] : counts) {
    if (c > best) best = c, peak = b;
  }
  const int floor_count = std::max(1, static_cast<int>(fraction * best));
  int lo = peak, hi = peak;
  while (counts.count(lo - 1) && counts[lo - 1] >= floor_count) --lo;
  while (counts.count(hi + 1) && counts[hi + 1] >= floor_count) ++hi;
  std::vector<int> kept;
  for (int i : p->indices) {
    const int b = cellIndex(axis.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - p->centroid), bin);
    if (b >= lo && b <= hi) kept.push_back(i);
  }
  p->indices.swap(kept);
}

/// Keeps the flight's own width: drops strips such as the edge of the slab a flight arrives
/// at, which lie close to the flight's plane but run sideways.
void trimLaterally(const AnalysedCloud& cloud, double bin, PlaneCandidate* p) {
  detail::fitPlane(cloud, p);
  const Vec3 ascent = ascentDirection(p->normal);
  if (ascent.isZero()) return;
  trimAlong(cloud, p->normal.cross(ascent), 0.3, bin, p);
}

/// The points grouped into 3D-connected parts (points in the same or touching cells of `cell`),
/// each group in input order; groups ordered by their first point.
std::vector<std::vector<int>> connectedGroups(const AnalysedCloud& cloud, const std::vector<int>& idx, double cell) {
  std::unordered_map<std::int64_t, std::vector<int>> cells;  // cell -> slots into idx
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Point3f& q = cloud.points[static_cast<std::size_t>(idx[k])];
    cells[cellKey(cellIndex(q.x(), cell), cellIndex(q.y(), cell), cellIndex(q.z(), cell))].push_back(static_cast<int>(k));
  }
  detail::DisjointSets sets(idx.size());
  for (const auto& [key, slots] : cells) {
    for (std::size_t k = 1; k < slots.size(); ++k) sets.unite(slots[0], slots[k]);
    int x, y, z;
    detail::cellCoords(key, &x, &y, &z);
    for (int d = 0; d < 27; ++d) {
      const auto it = cells.find(cellKey(x + d % 3 - 1, y + (d / 3) % 3 - 1, z + d / 9 - 1));
      if (it != cells.end()) sets.unite(slots[0], it->second[0]);
    }
  }
  std::map<int, std::vector<int>> groups;  // root (its smallest slot) -> members
  for (std::size_t k = 0; k < idx.size(); ++k) groups[sets.find(static_cast<int>(k))].push_back(idx[k]);
  std::vector<std::vector<int>> out;
  for (auto& [root, members] : groups) out.push_back(std::move(members));
  return out;
}

/// Keeps the largest 3D-connected part of the points.
void keepLargestComponent(const AnalysedCloud& cloud, double cell, std::vector<int>* idx) {
  if (idx->empty()) return;
  std::vector<std::vector<int>> groups = connectedGroups(cloud, *idx, cell);
  std::size_t best = 0;
  for (std::size_t g = 1; g < groups.size(); ++g) {
    if (groups[g].size() > groups[best].size()) best = g;
  }
  idx->swap(groups[best]);
}

/// Fraction of the flight's bounding rectangle (ascent x lateral) that its points cover.
double fillRatio(const AnalysedCloud& cloud, const PlaneCandidate& p, double area_cell) {
  const FlightBox box(cloud, p);
  if (!box.valid()) return 0.0;
  return detail::projectedArea(cloud, p, area_cell) / box.area();
}

/// Flights are inclined within these [deg].
constexpr double kMinFlightDeg = 15.0;
constexpr double kMaxFlightDeg = 50.0;
/// A plane no larger than this lying wholly on a flight found by shape is part of it [m^2].
constexpr double kMaxPieceOnFlightM2 = 3.0;

/// Extends a flight found by shape along its ascent: clutter points within its width that lie
/// on its staircase (within `tolerance_m` of it), taken from its ends outwards while no gap
/// along the ascent is longer than one and a half steps. RANSAC leaves a flight's end in the
/// pool of an earlier plane (through a slab edge and the flight's foot) and its fit stops there.
void extendAlongTheStaircase(const AnalysedCloud& cloud, const std::vector<int>& pool, const std::vector<bool>& used,
                             const PlaneCandidate& plane, const detail::SawtoothFit& fit, double tolerance_m,
                             std::vector<int>* flight) {
  PlaneCandidate own_points = plane;  // the plane's frame, the points kept so far
  own_points.indices = *flight;
  const FlightBox box(cloud, own_points);
  if (!box.valid()) return;
  std::unordered_set<int> own(flight->begin(), flight->end());
  const double step_m = std::hypot(fit.run_m, fit.rise_m), max_gap = 1.5 * step_m;
  std::vector<std::pair<double, int>> below, above;  // (distance past the end, point)
  for (int i : pool) {
    if (used[static_cast<std::size_t>(i)] || own.count(i)) continue;
    const Vec3 d = cloud.points[static_cast<std::size_t>(i)].cast<double>() - box.centroid;
    const double a = box.ascent.dot(d), l = box.lateral.dot(d);
    if (l < box.llo - 0.1 || l > box.lhi + 0.1 || (a >= box.alo && a <= box.ahi)) continue;
    if (std::abs(detail::sawtoothResidual(fit, plane.inclination_rad, {a, box.normal.dot(d)})) > tolerance_m) continue;
    (a > box.ahi ? above : below).push_back({a > box.ahi ? a - box.ahi : box.alo - a, i});
  }
  for (auto* side : {&below, &above}) {
    std::sort(side->begin(), side->end());
    double reach = 0.0;
    for (const auto& [dist, i] : *side) {
      if (dist - reach > max_gap) break;
      reach = std::max(reach, dist);
      flight->push_back(i);
    }
  }
}

}  // namespace

namespace detail {

std::vector<PlaneCandidate> stairsFromClutter(const AnalysedCloud& cloud, const StairConfig& config,
                                              const ClutterScale& scale, std::vector<int>* clutter) {
  std::vector<PlaneCandidate> flights;
  if (clutter->size() < scale.min_points) return flights;
  const std::vector<std::vector<int>> groups = connectedGroups(cloud, *clutter, scale.cell_m);
  std::vector<bool> used(cloud.points.size(), false);
  std::mt19937 rng(1);  // fixed seed: the same cloud gives the same map
  const double band = flightBand(config);
  // RANSAC counts the points within this of a plane: on a sparse scan the sawtooth's own
  // height, so that a plane between a flight and its underside counts fewer than the flight's.
  const double count_band = scale.max_sawtooth_ratio > 0.0 ? 0.4 * config.max_riser_m : band;
  auto accept = [&](PlaneCandidate& p) {
    const double dz = detail::heightSpan(cloud, p.indices);
    const double incl = p.inclination_rad / kDeg;
    if (p.indices.size() < scale.min_points || incl < kMinFlightDeg || incl > kMaxFlightDeg) return false;
    if (dz < config.min_treads * config.min_riser_m + config.min_riser_m) return false;
    if (p.rms_m < 0.01 || p.rms_m > 0.5 * config.max_riser_m) return false;
    if (detail::projectedArea(cloud, p, scale.area_cell_m) < config.min_flight_area_m2) return false;
    if (fillRatio(cloud, p, scale.area_cell_m) < config.min_fill_ratio * scale.full_fill) return false;
    if (scale.max_sawtooth_ratio > 0.0) {
      const Vec3 ascent = ascentDirection(p.normal);
      const std::vector<detail::PlaneOffset> offsets = planeOffsets(cloud, p, ascent);
      const detail::SawtoothFit fit = flightSawtooth(config, p, offsets, 200);
      // Points scattered evenly over the band fit some staircase too, the better the fewer they
      // are: of 25, 40, 60 and 100 such points the best fit's ratio fell to 0.51, 0.63, 0.67 and
      // 0.74 (100 draws each); a flight's is about 0.45 at 1.6 cm noise, 0.6 at 2.8 cm.
      const double n_fit = static_cast<double>(std::min<std::size_t>(offsets.size(), 200));
      const double max_ratio = std::min(scale.max_sawtooth_ratio, 1.0 - 2.6 / std::sqrt(n_fit));
      if (fit.ratio() > max_ratio) return false;
      {  // as many steps as a flight has: a sawtooth of two or three teeth is a ledge or a sill
        double lo = 1e300, hi = -1e300;
        for (const detail::PlaneOffset& o : offsets) lo = std::min(lo, o.along), hi = std::max(hi, o.along);
        const double step_m = std::hypot(fit.run_m, fit.rise_m);
        if (hi - lo < (config.min_treads + 1) * step_m) return false;
      }
      // The flight is what lies on the staircase; the rest (a wall's strip, a rail) is clutter.
      std::vector<int> on;
      for (std::size_t k = 0; k < p.indices.size(); ++k) {
        if (std::abs(detail::sawtoothResidual(fit, p.inclination_rad, offsets[k])) <= 0.5 * band) on.push_back(p.indices[k]);
      }
      if (on.size() < scale.min_points) return false;
      extendAlongTheStaircase(cloud, *clutter, used, p, fit, 0.5 * band, &on);
      p.indices.swap(on);
      detail::fitPlane(cloud, &p);
    }
    p.kind = PlaneKind::kStair;
    for (int i : p.indices) used[static_cast<std::size_t>(i)] = true;
    flights.push_back(p);
    return true;
  };
  // Points near each point, for local sampling.
  std::unordered_map<std::int64_t, std::vector<int>> near_cells;
  const double near_cell = scale.sample_radius_m;
  auto nearKey = [&](const Vec3& q) {
    return cellKey(cellIndex(q.x(), near_cell), cellIndex(q.y(), near_cell), cellIndex(q.z(), near_cell));
  };
  for (const std::vector<int>& group : groups) {
    if (group.size() < scale.min_points) continue;
    {  // A group holding one flight: fit, trim what is far off (posts, rails), refit.
      PlaneCandidate p;
      p.indices = group;
      for (int pass = 0; pass < 2 && p.indices.size() >= scale.min_points; ++pass) {
        detail::fitPlane(cloud, &p);
        std::vector<int> near;
        for (int i : p.indices) {
          if (std::abs(p.normal.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>()) - p.offset()) <= config.max_riser_m) near.push_back(i);
        }
        p.indices.swap(near);
      }
      if (p.indices.size() >= scale.min_points) {
        trimLaterally(cloud, std::max(0.1, scale.cell_m), &p);
        detail::fitPlane(cloud, &p);
        if (accept(p)) continue;
      }
    }
    std::vector<int> remaining = group;
    // A group may hold several flights, their handrails and bits of floor: take the best
    // stair-like plane (RANSAC, inliers within the sawtooth's band), then look again.
    for (int flight = 0; flight < 16 && remaining.size() >= scale.min_points; ++flight) {
      if (near_cell > 0.0) {
        near_cells.clear();
        for (int i : remaining) near_cells[nearKey(cloud.points[static_cast<std::size_t>(i)].cast<double>())].push_back(i);
      }
      std::uniform_int_distribution<std::size_t> pick(0, remaining.size() - 1);
      auto pickNear = [&](const Vec3& a) -> int {
        if (near_cell <= 0.0) return remaining[pick(rng)];
        const int cx = cellIndex(a.x(), near_cell), cy = cellIndex(a.y(), near_cell), cz = cellIndex(a.z(), near_cell);
        const int d = std::uniform_int_distribution<int>(0, 26)(rng);
        const auto it = near_cells.find(cellKey(cx + d % 3 - 1, cy + (d / 3) % 3 - 1, cz + d / 9 - 1));
        if (it == near_cells.end()) return -1;
        return it->second[std::uniform_int_distribution<std::size_t>(0, it->second.size() - 1)(rng)];
      };
      // Hypotheses are counted on at most max_count_points of the points, evenly thinned.
      const std::size_t count_stride =
          scale.max_count_points > 0 ? std::max<std::size_t>(1, remaining.size() / scale.max_count_points) : 1;
      std::size_t best_count = 0;
      Vec3 best_n = Vec3::UnitZ(), best_c = Vec3::Zero();
      for (int it = 0; it < scale.ransac_iterations; ++it) {
        const Vec3 a = cloud.points[static_cast<std::size_t>(remaining[pick(rng)])].cast<double>();
        const int jb = pickNear(a), jc = pickNear(a);
        if (jb < 0 || jc < 0) continue;
        const Vec3 b = cloud.points[static_cast<std::size_t>(jb)].cast<double>();
        const Vec3 c = cloud.points[static_cast<std::size_t>(jc)].cast<double>();
        Vec3 n = (b - a).cross(c - a);
        if (n.norm() < 1e-6) continue;
        n.normalize();
        const double incl = inclinationRad(n) / kDeg;
        if (incl < kMinFlightDeg || incl > kMaxFlightDeg) continue;
        std::size_t count = 0;
        for (std::size_t k = 0; k < remaining.size(); k += count_stride) {
          count += std::abs(n.dot(cloud.points[static_cast<std::size_t>(remaining[k])].cast<double>() - a)) <= count_band ? 1 : 0;
        }
        if (count > best_count) best_count = count, best_n = n, best_c = a;
      }
      best_count *= count_stride;
      if (best_count < scale.min_points) break;
      if (scale.max_sawtooth_ratio > 0.0) {
        // A flight's underside lies parallel below it, a band's width or so: a plane between
        // the two counts as many points as the flight's own. Move to the fullest layer near
        // the plane, a sawtooth's height thick (risers' height in the plane plus noise).
        const double half = 0.4 * config.max_riser_m;
        std::vector<double> offs;
        for (int i : remaining) {
          const double o = best_n.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - best_c);
          if (std::abs(o) <= 2.0 * band + half) offs.push_back(o);
        }
        std::sort(offs.begin(), offs.end());
        std::size_t lo = 0, best_lo = 0, best_hi = 0;
        for (std::size_t hi = 0; hi < offs.size(); ++hi) {
          while (offs[hi] - offs[lo] > 2.0 * half) ++lo;
          if (hi + 1 - lo > best_hi - best_lo) best_lo = lo, best_hi = hi + 1;
        }
        if (best_hi > best_lo) {
          double mean = 0.0;
          for (std::size_t k = best_lo; k < best_hi; ++k) mean += offs[k];
          best_c += best_n * (mean / static_cast<double>(best_hi - best_lo));
        }
      }
      std::vector<bool> taken_now(cloud.points.size(), false);
      for (int i : remaining) {  // the RANSAC inliers leave the pool whatever they turn out to be
        if (std::abs(best_n.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - best_c)) <= band) {
          taken_now[static_cast<std::size_t>(i)] = true;
        }
      }
      PlaneCandidate p;
      for (int pass = 0; pass < 3; ++pass) {  // inliers of the best plane, trimmed and refitted
        p.indices.clear();
        for (int i : remaining) {
          if (std::abs(best_n.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - best_c)) <= band) p.indices.push_back(i);
        }
        if (p.indices.size() < scale.min_points) break;
        keepLargestComponent(cloud, scale.cell_m, &p.indices);
        if (p.indices.size() < scale.min_points) break;
        trimLaterally(cloud, std::max(0.1, scale.cell_m), &p);
        if (p.indices.size() < scale.min_points) break;
        detail::fitPlane(cloud, &p);
        best_n = p.normal;
        best_c = p.centroid;
      }
      for (int i : p.indices) taken_now[static_cast<std::size_t>(i)] = true;
      std::vector<int> next;
      for (int i : remaining) {
        if (!taken_now[static_cast<std::size_t>(i)]) next.push_back(i);
      }
      remaining.swap(next);
      detail::fitPlane(cloud, &p);
      accept(p);
    }
  }
  std::vector<int> rest;
  for (int i : *clutter) {
    if (!used[static_cast<std::size_t>(i)]) rest.push_back(i);
  }
  clutter->swap(rest);
  return flights;
}

/// A flight fits a staircase clearly when its ratio (stair_sawtooth.hpp) is at most this.
constexpr double kMaxExtendRatio = 0.75;
/// An extension holds at least this fraction of the flight's points per step, per step it adds.
constexpr double kMinExtendDensity = 0.25;
/// Clutter within this of a level plane's point (horizontally) and at its height lies on it [m].
constexpr double kLevelReachM = 0.15;

/// A flight found by its treads can stop short of its landing or floor: treads that did not
/// chain (at the corner of an L-shaped stair, where a rail and the landing's edge blend the
/// normals, random building 4 left a flight's lowest 0.9 m in the clutter, and with it the
/// flight's line to its landing) stay clutter. The clutter on the flight's staircase that
/// continues it without a gap joins it (extendAlongTheStaircase), for every flight whose
/// points fit a staircase clearly (ratio at most kMaxExtendRatio).
int extendFlightsAlongTheirStaircases(const AnalysedCloud& cloud, const StairConfig& config, std::size_t first,
                                      ClassifiedPlanes* planes) {
  if (first >= planes->traversable.size()) return 0;
  const double band = flightBand(config);
  std::vector<bool> taken(cloud.points.size(), false);
  // Clutter at the height of a level plane beside it (a landing's or a floor's edge, whose
  // normals the flight's end blends) is that plane's, not a step: a flight continued onto it
  // reaches over the landing and takes the landing's obstacles into its grid by the line. Such
  // points are never taken.
  std::vector<bool> skip(cloud.points.size(), false);
  {
    std::unordered_map<std::int64_t, std::vector<int>> level_cells;
    // Cells kLevelReachM wide and tall: a storey's floor points do not share a column's cells
    // with the floors above and below it.
    auto cellOf = [&](const Vec3& q, int dx, int dy, int dz) {
      return cellKey(cellIndex(q.x(), kLevelReachM) + dx, cellIndex(q.y(), kLevelReachM) + dy, cellIndex(q.z(), kLevelReachM) + dz);
    };
    for (std::size_t k = 0; k < first; ++k) {
      const PlaneCandidate& p = planes->traversable[k];
      if (p.kind != PlaneKind::kFloor) continue;
      for (int i : p.indices) level_cells[cellOf(cloud.points[static_cast<std::size_t>(i)].cast<double>(), 0, 0, 0)].push_back(i);
    }
    for (int i : planes->clutter) {
      const Vec3 q = cloud.points[static_cast<std::size_t>(i)].cast<double>();
      bool on_level = false;
      for (int dx = -1; dx <= 1 && !on_level; ++dx) {
        for (int dy = -1; dy <= 1 && !on_level; ++dy) {
          for (int dz = -1; dz <= 1 && !on_level; ++dz) {
            const auto it = level_cells.find(cellOf(q, dx, dy, dz));
            if (it == level_cells.end()) continue;
            for (int j : it->second) {
              const Vec3 d = cloud.points[static_cast<std::size_t>(j)].cast<double>() - q;
              if (std::abs(d.z()) <= config.tread_height_tol_m && d.head<2>().norm() <= kLevelReachM) {
                on_level = true;
                break;
              }
            }
          }
        }
      }
      skip[static_cast<std::size_t>(i)] = on_level;
    }
  }
  int extended = 0;
  for (std::size_t k = first; k < planes->traversable.size(); ++k) {
    PlaneCandidate& p = planes->traversable[k];
    const Vec3 ascent = ascentDirection(p.normal);
    if (ascent.isZero()) continue;
    const detail::SawtoothFit fit = flightSawtooth(config, p, planeOffsets(cloud, p, ascent), 250);
    if (fit.run_m <= 0.0 || fit.ratio() > kMaxExtendRatio) continue;
    std::vector<int> flight = p.indices;
    const std::size_t before = flight.size();
    extendAlongTheStaircase(cloud, planes->clutter, skip, p, fit, 0.5 * band, &flight);
    if (flight.size() == before) continue;
    // Only a flight that stopped a step or more short is extended: a few blurred edge points
    // past a whole flight's ends would only tilt its refit (and move its lines).
    {
      double lo = 1e300, hi = -1e300, new_lo = 1e300, new_hi = -1e300;
      for (std::size_t j = 0; j < flight.size(); ++j) {
        const double a = ascent.dot(cloud.points[static_cast<std::size_t>(flight[j])].cast<double>() - p.centroid);
        if (j < before) lo = std::min(lo, a), hi = std::max(hi, a);
        new_lo = std::min(new_lo, a), new_hi = std::max(new_hi, a);
      }
      const double step_m = std::hypot(fit.run_m, fit.rise_m);
      if (lo - new_lo < step_m && new_hi - hi < step_m) continue;
      // ... and steps, not a few stray points a step away: the points taken per step of the
      // extension at least kMinExtendDensity of the flight's own per step.
      const double own_per_step = static_cast<double>(before) * step_m / std::max(step_m, hi - lo);
      const double steps_added = ((lo - new_lo) + (new_hi - hi)) / step_m;
      if (static_cast<double>(flight.size() - before) < kMinExtendDensity * own_per_step * steps_added) continue;
    }
    for (std::size_t j = before; j < flight.size(); ++j) taken[static_cast<std::size_t>(flight[j])] = skip[static_cast<std::size_t>(flight[j])] = true;
    p.indices.swap(flight);
    std::sort(p.indices.begin(), p.indices.end());
    detail::fitPlane(cloud, &p);
    ++extended;
  }
  if (extended > 0) {
    std::vector<int> rest;
    for (int i : planes->clutter) {
      if (!taken[static_cast<std::size_t>(i)]) rest.push_back(i);
    }
    planes->clutter.swap(rest);
  }
  return extended;
}

}  // namespace detail

int recoverSparseFlights(const AnalysedCloud& cloud, const StairConfig& config, ClassifiedPlanes* planes) {
  const double spacing = detail::medianSpacing(cloud);
  if (!(spacing > 0.0)) return 0;
  // Density of a random scatter with this median nearest-neighbour spacing.
  const double density = std::log(2.0) / (M_PI * spacing * spacing);
  ClutterScale scale;
  scale.cell_m = std::max(0.1, 2.0 * spacing);
  scale.area_cell_m = std::max(kAreaCellM, 2.5 * spacing);
  // A surface wholly seen at this density leaves a cell empty with probability exp(-points per cell).
  scale.full_fill = 1.0 - std::exp(-density * scale.area_cell_m * scale.area_cell_m);
  scale.min_points = static_cast<std::size_t>(std::clamp(1.5 * config.min_flight_area_m2 * density, 25.0, 100.0));
  scale.sample_radius_m = 0.5;
  scale.ransac_iterations = 600;
  scale.max_count_points = 4000;
  scale.max_sawtooth_ratio = 0.75;
  // Inclined planes steeper than a ramp may be a flight that region growing took for a ramp
  // (its sawtooth blurred into one smooth segment): their points join the search, and a plane
  // that loses most of them to a flight is gone.
  std::vector<int> pool = planes->clutter;
  std::vector<std::size_t> steep;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    const PlaneCandidate& p = planes->traversable[k];
    if (p.kind != PlaneKind::kRamp || p.inclination_rad < kMinFlightDeg * kDeg || p.inclination_rad > kMaxFlightDeg * kDeg) continue;
    if (!p.fixed_normal.isZero()) continue;  // a ramp piece fitted through a voxel map's terraces
    steep.push_back(k);
    pool.insert(pool.end(), p.indices.begin(), p.indices.end());
  }
  std::sort(pool.begin(), pool.end());
  std::vector<PlaneCandidate> found = stairsFromClutter(cloud, config, scale, &pool);
  std::vector<bool> in_flight(cloud.points.size(), false);
  for (const PlaneCandidate& f : found) {
    for (int i : f.indices) in_flight[static_cast<std::size_t>(i)] = true;
  }
  std::vector<bool> dissolved(planes->traversable.size(), false);
  for (std::size_t k : steep) {
    PlaneCandidate& p = planes->traversable[k];
    std::vector<int> left;
    for (int i : p.indices) {
      if (!in_flight[static_cast<std::size_t>(i)]) left.push_back(i);
    }
    if (left.size() == p.indices.size()) continue;
    if (2 * left.size() < p.indices.size()) {
      dissolved[k] = true;
    } else {
      p.indices.swap(left);
      detail::fitPlane(cloud, &p);
    }
  }
  {  // the clutter: what is left of it and of the dissolved planes
    std::vector<int> rest;
    for (int i : planes->clutter) {
      if (!in_flight[static_cast<std::size_t>(i)]) rest.push_back(i);
    }
    for (std::size_t k : steep) {
      if (!dissolved[k]) continue;
      for (int i : planes->traversable[k].indices) {
        if (!in_flight[static_cast<std::size_t>(i)]) rest.push_back(i);
      }
    }
    std::sort(rest.begin(), rest.end());
    planes->clutter.swap(rest);
  }
  // Small level or inclined pieces partly on a flight (a few treads that made a segment or a
  // layer with the edge of the landing or floor beside them) give the flight what lies in its
  // box: left whole, they come between it and its landings. What is left of a piece stays a
  // plane if it is most of it, else it is clutter again.
  std::vector<bool> absorbed = dissolved;
  for (PlaneCandidate& f : found) {
    const FlightBox box(cloud, f);
    if (!box.valid()) continue;
    for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
      PlaneCandidate& p = planes->traversable[k];
      if (absorbed[k] || p.kind == PlaneKind::kStair) continue;
      if (detail::projectedArea(cloud, p, scale.area_cell_m) > kMaxPieceOnFlightM2) continue;
      std::vector<int> on, off;
      for (int i : p.indices) {
        (box.contains(cloud.points[static_cast<std::size_t>(i)], 0.3, 0.1, flightBand(config)) ? on : off).push_back(i);
      }
      if (10 * on.size() < 3 * p.indices.size()) continue;
      f.indices.insert(f.indices.end(), on.begin(), on.end());
      if (2 * off.size() < p.indices.size()) {
        planes->clutter.insert(planes->clutter.end(), off.begin(), off.end());
        absorbed[k] = true;
      } else {
        p.indices.swap(off);
        detail::fitPlane(cloud, &p);
      }
    }
  }
  std::sort(planes->clutter.begin(), planes->clutter.end());
  std::vector<PlaneCandidate> kept;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    if (!absorbed[k]) kept.push_back(std::move(planes->traversable[k]));
  }
  planes->traversable.swap(kept);
  for (PlaneCandidate& f : found) {
    std::sort(f.indices.begin(), f.indices.end());
    detail::fitPlane(cloud, &f);
    planes->traversable.push_back(std::move(f));
  }
  return static_cast<int>(found.size());
}

}  // namespace planemap::compiler
