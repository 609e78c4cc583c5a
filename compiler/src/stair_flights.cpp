// Stage 3b (Merge, Sec. III): the treads and risers of each stair flight become one inclined
// stair plane. Two ways find a flight: a chain of level treads rising step by step (treads
// from region growing, or level patches of the points it left unsegmented), and, for flights
// whose steps are too blurred for either, a stair-like plane fitted to the connected clutter.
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
#include "stair_chains.hpp"

namespace planemap::compiler {
namespace {

using detail::cellIndex;
using detail::cellKey;
using detail::kAreaCellM;
using detail::kDeg;
using detail::minorHorizontalExtent;
using detail::Tread;


/// True if some point of b lies within about 0.1 m of a point of a.
bool touches(const AnalysedCloud& cloud, const std::vector<int>& a, const std::vector<int>& b) {
  const double rc = 0.1;
  std::unordered_set<std::int64_t> near;
  for (int i : a) {
    const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
    near.insert(cellKey(cellIndex(q.x(), rc), cellIndex(q.y(), rc), cellIndex(q.z(), rc)));
  }
  for (int i : b) {
    const Point3f& q = cloud.points[static_cast<std::size_t>(i)];
    const int cx = cellIndex(q.x(), rc), cy = cellIndex(q.y(), rc), cz = cellIndex(q.z(), rc);
    for (int d = 0; d < 27; ++d) {
      if (near.count(cellKey(cx + d % 3 - 1, cy + (d / 3) % 3 - 1, cz + d / 9 - 1))) return true;
    }
  }
  return false;
}

/// A flight's extent in its own axes: along the ascent and sideways, about its centroid.
struct FlightBox {
  Vec3 centroid, normal, ascent, lateral;
  double alo = 1e300, ahi = -1e300, llo = 1e300, lhi = -1e300;

  FlightBox(const AnalysedCloud& cloud, const PlaneCandidate& flight)
      : centroid(flight.centroid), normal(flight.normal), ascent(ascentDirection(flight.normal)),
        lateral(flight.normal.cross(ascent)) {
    for (int i : flight.indices) {
      const Vec3 d = cloud.points[static_cast<std::size_t>(i)].cast<double>() - centroid;
      alo = std::min(alo, ascent.dot(d)), ahi = std::max(ahi, ascent.dot(d));
      llo = std::min(llo, lateral.dot(d)), lhi = std::max(lhi, lateral.dot(d));
    }
  }
  bool valid() const { return !ascent.isZero(); }
  double area() const { return std::max(1e-6, (ahi - alo) * (lhi - llo)); }
  /// Inside the box widened by the margins, within `band` of the plane.
  bool contains(const Point3f& p, double ascent_margin, double lateral_margin, double band) const {
    const Vec3 d = p.cast<double>() - centroid;
    const double a = ascent.dot(d), l = lateral.dot(d);
    return a >= alo - ascent_margin && a <= ahi + ascent_margin && l >= llo - lateral_margin && l <= lhi + lateral_margin &&
           std::abs(normal.dot(d)) <= band;
  }
};

/// Risers: the points of low vertical segments touching the flight that lie within the
/// flight's band (its lateral and ascent extent, within max_riser_m of its plane) join it.
/// A slab edge the flight arrives at only gives up the part behind the flight.
void absorbRisers(const AnalysedCloud& cloud, const StairConfig& config, PlaneCandidate* stair,
                  std::vector<PlaneCandidate>* vertical, std::vector<bool>* removed) {
  detail::fitPlane(cloud, stair);
  const FlightBox box(cloud, *stair);
  for (std::size_t v = 0; v < vertical->size(); ++v) {
    if ((*removed)[v]) continue;
    PlaneCandidate& p = (*vertical)[v];
    const double dz = detail::heightSpan(cloud, p.indices);
    if (dz > config.max_riser_m + 0.1) continue;
    if (!touches(cloud, stair->indices, p.indices)) continue;
    std::vector<int> rest;
    for (int i : p.indices) {
      if (box.contains(cloud.points[static_cast<std::size_t>(i)], 0.1, 0.05, config.max_riser_m)) {
        stair->indices.push_back(i);
      } else {
        rest.push_back(i);
      }
    }
    p.indices.swap(rest);
    if (p.indices.size() < 10) (*removed)[v] = true;
  }
}

/// Moves the points lying in a flight's box (the ascent and lateral extent of its points so
/// far, widened by `margin_m`, within `band_m` of its plane) into the flight.
void absorbInBox(const AnalysedCloud& cloud, double margin_m, double band_m, PlaneCandidate* flight,
                 std::vector<int>* points) {
  detail::fitPlane(cloud, flight);
  const FlightBox box(cloud, *flight);
  if (!box.valid()) return;
  std::vector<int> rest;
  for (int i : *points) {
    (box.contains(cloud.points[static_cast<std::size_t>(i)], margin_m, margin_m, band_m) ? flight->indices : rest).push_back(i);
  }
  std::sort(flight->indices.begin(), flight->indices.end());
  points->swap(rest);
}

/// Keeps the contiguous run of 0.1 m bins along `axis` around the fullest one whose counts
/// reach `fraction` of it.
void trimAlong(const AnalysedCloud& cloud, const Vec3& axis, double fraction, PlaneCandidate* p) {
  const double bin = 0.1;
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
void trimLaterally(const AnalysedCloud& cloud, PlaneCandidate* p) {
  detail::fitPlane(cloud, p);
  const Vec3 ascent = ascentDirection(p->normal);
  if (ascent.isZero()) return;
  trimAlong(cloud, p->normal.cross(ascent), 0.3, p);
}

/// The points grouped into 3D-connected parts (points in the same or touching 0.1 m cells),
/// each group in input order; groups ordered by their first point.
std::vector<std::vector<int>> connectedGroups(const AnalysedCloud& cloud, const std::vector<int>& idx) {
  const double cell = 0.1;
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
void keepLargestComponent(const AnalysedCloud& cloud, std::vector<int>* idx) {
  if (idx->empty()) return;
  std::vector<std::vector<int>> groups = connectedGroups(cloud, *idx);
  std::size_t best = 0;
  for (std::size_t g = 1; g < groups.size(); ++g) {
    if (groups[g].size() > groups[best].size()) best = g;
  }
  idx->swap(groups[best]);
}

/// Fraction of the flight's bounding rectangle (ascent x lateral) that its points cover.
double fillRatio(const AnalysedCloud& cloud, const PlaneCandidate& p) {
  const FlightBox box(cloud, p);
  if (!box.valid()) return 0.0;
  return detail::projectedArea(cloud, p, kAreaCellM) / box.area();
}

/// Stair flights whose treads region growing could not separate (normals blend over short
/// risers): connected clutter whose best plane is inclined like a stair and whose points
/// scatter about it like a sawtooth. Returns the flights' points, refitted and trimmed.
std::vector<PlaneCandidate> stairsFromClutter(const AnalysedCloud& cloud, const StairConfig& config,
                                              std::vector<int>* clutter) {
  std::vector<PlaneCandidate> flights;
  if (clutter->size() < 50) return flights;
  const std::vector<std::vector<int>> groups = connectedGroups(cloud, *clutter);
  std::vector<bool> used(cloud.points.size(), false);
  std::mt19937 rng(1);  // fixed seed: the same cloud gives the same map
  const double band = 0.6 * config.max_riser_m;
  auto accept = [&](PlaneCandidate& p) {
    const double dz = detail::heightSpan(cloud, p.indices);
    const double incl = p.inclination_rad / kDeg;
    if (p.indices.size() < 100 || incl < 15.0 || incl > 50.0) return false;
    if (dz < config.min_treads * config.min_riser_m + config.min_riser_m) return false;
    if (p.rms_m < 0.01 || p.rms_m > 0.5 * config.max_riser_m) return false;
    if (detail::projectedArea(cloud, p, kAreaCellM) < config.min_flight_area_m2) return false;
    if (fillRatio(cloud, p) < config.min_fill_ratio) return false;
    p.kind = PlaneKind::kStair;
    for (int i : p.indices) used[static_cast<std::size_t>(i)] = true;
    flights.push_back(p);
    return true;
  };
  for (const std::vector<int>& group : groups) {
    if (group.size() < 100) continue;
    {  // A group holding one flight: fit, trim what is far off (posts, rails), refit.
      PlaneCandidate p;
      p.indices = group;
      for (int pass = 0; pass < 2 && p.indices.size() >= 100; ++pass) {
        detail::fitPlane(cloud, &p);
        std::vector<int> near;
        for (int i : p.indices) {
          if (std::abs(p.normal.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>()) - p.offset()) <= config.max_riser_m) near.push_back(i);
        }
        p.indices.swap(near);
      }
      if (p.indices.size() >= 100) {
        trimLaterally(cloud, &p);
        detail::fitPlane(cloud, &p);
        if (accept(p)) continue;
      }
    }
    std::vector<int> remaining = group;
    // A group may hold several flights, their handrails and bits of floor: take the best
    // stair-like plane (RANSAC, inliers within the sawtooth's band), then look again.
    for (int flight = 0; flight < 16 && remaining.size() >= 100; ++flight) {
      std::uniform_int_distribution<std::size_t> pick(0, remaining.size() - 1);
      std::size_t best_count = 0;
      Vec3 best_n = Vec3::UnitZ(), best_c = Vec3::Zero();
      for (int it = 0; it < 300; ++it) {
        const Vec3 a = cloud.points[static_cast<std::size_t>(remaining[pick(rng)])].cast<double>();
        const Vec3 b = cloud.points[static_cast<std::size_t>(remaining[pick(rng)])].cast<double>();
        const Vec3 c = cloud.points[static_cast<std::size_t>(remaining[pick(rng)])].cast<double>();
        Vec3 n = (b - a).cross(c - a);
        if (n.norm() < 1e-6) continue;
        n.normalize();
        const double incl = inclinationRad(n) / kDeg;
        if (incl < 15.0 || incl > 50.0) continue;
        std::size_t count = 0;
        for (int i : remaining) count += std::abs(n.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>() - a)) <= band ? 1 : 0;
        if (count > best_count) best_count = count, best_n = n, best_c = a;
      }
      if (best_count < 100) break;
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
        if (p.indices.size() < 100) break;
        keepLargestComponent(cloud, &p.indices);
        if (p.indices.size() < 100) break;
        trimLaterally(cloud, &p);
        if (p.indices.size() < 100) break;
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


}  // namespace

int mergeStairs(const AnalysedCloud& cloud, const StairConfig& config, ClassifiedPlanes* planes) {
  std::vector<bool> remove_traversable(planes->traversable.size(), false);
  std::vector<bool> remove_vertical(planes->vertical.size(), false);
  // Tread segments: level and no deeper than a tread (judged before they absorb clutter). A
  // strip a quarter of a tread deep or less whose fit tilts by more than 10° still counts as
  // level if its heights spread within half the tread height tolerance: the tilt of so narrow
  // a strip is noise.
  const double spacing = detail::medianSpacing(cloud);
  const double max_depth = std::max(config.max_tread_depth_m, 5.0 * spacing);
  std::vector<int> tread_segments;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    const PlaneCandidate& p = planes->traversable[k];
    const double depth = minorHorizontalExtent(cloud, p.indices);
    if (depth > max_depth) continue;
    const bool narrow_and_flat =
        depth <= 0.25 * max_depth && detail::heightStdDev(cloud, p.indices) <= 0.5 * config.tread_height_tol_m;
    if (p.inclination_rad > 10.0 * kDeg && !narrow_and_flat) continue;
    tread_segments.push_back(static_cast<int>(k));
  }
  // Clutter lying on the planes found so far is theirs.
  detail::absorbClutter(cloud, 0.025, 0.0, 3, 0, planes);
  // The pool: the rest of the clutter, small treads and low vertical segments (risers). Treads
  // too big for the pool (wide flights) take part in the chains as segments.
  std::vector<int> pool = planes->clutter;
  std::vector<Tread> treads;
  for (int k : tread_segments) {
    const PlaneCandidate& p = planes->traversable[static_cast<std::size_t>(k)];
    if (detail::projectedArea(cloud, p, kAreaCellM) >= 1.0) {
      treads.push_back(Tread{p.indices, p.centroid.z(), k});
    } else {
      pool.insert(pool.end(), p.indices.begin(), p.indices.end());
    }
  }
  for (const PlaneCandidate& p : planes->vertical) {
    if (detail::heightSpan(cloud, p.indices) > config.max_riser_m + 0.1) continue;
    pool.insert(pool.end(), p.indices.begin(), p.indices.end());
  }
  std::sort(pool.begin(), pool.end());
  // 1. Chains of treads; the points of the pool on a flight (its risers, the blurred edges of
  //    its steps) are the flight's.
  {
    std::vector<Tread> patches = detail::levelPatches(cloud, pool, config, spacing, max_depth);
    for (Tread& t : patches) treads.push_back(std::move(t));
  }
  std::vector<PlaneCandidate> stairs = detail::flightsFromTreads(cloud, config, spacing, treads, &remove_traversable);
  // The width of a chained flight is that of its treads; what it takes later beside them (the
  // edges of the slabs it meets, beyond its handrails) goes back to the clutter at the end.
  std::vector<FlightBox> widths;
  for (const PlaneCandidate& st : stairs) widths.emplace_back(cloud, st);
  detail::removePointsOf(stairs, cloud.points.size(), &pool);
  for (PlaneCandidate& st : stairs) absorbInBox(cloud, 0.05, 0.6 * config.max_riser_m, &st, &pool);
  // 2. Stair-like planes in what is left.
  for (PlaneCandidate& st : stairsFromClutter(cloud, config, &pool)) stairs.push_back(std::move(st));
  {
    detail::removePointsOf(stairs, cloud.points.size(), &planes->clutter);
    std::vector<bool> used(cloud.points.size(), false);
    for (const PlaneCandidate& st : stairs) {
      for (int i : st.indices) used[static_cast<std::size_t>(i)] = true;
    }
    // Segments that gave most of their points to a flight are gone; their rest is clutter.
    auto prune = [&](std::vector<PlaneCandidate>& segs, std::vector<bool>& removed) {
      for (std::size_t k = 0; k < segs.size(); ++k) {
        if (removed[k]) continue;
        std::vector<int> left;
        for (int i : segs[k].indices) {
          if (!used[static_cast<std::size_t>(i)]) left.push_back(i);
        }
        if (left.size() == segs[k].indices.size()) continue;
        if (left.size() * 10 < segs[k].indices.size() * 7) {
          removed[k] = true;
          planes->clutter.insert(planes->clutter.end(), left.begin(), left.end());
        } else {
          segs[k].indices.swap(left);
        }
      }
    };
    prune(planes->traversable, remove_traversable);
    prune(planes->vertical, remove_vertical);
  }

  for (PlaneCandidate& stair : stairs) absorbRisers(cloud, config, &stair, &planes->vertical, &remove_vertical);
  // Small level segments on a flight (treads that did segment) join it.
  std::vector<PlaneCandidate> kept;
  for (std::size_t k = 0; k < planes->traversable.size(); ++k) {
    if (remove_traversable[k]) continue;
    PlaneCandidate& p = planes->traversable[k];
    bool joined = false;
    if (detail::projectedArea(cloud, p, kAreaCellM) < 1.0) {
      for (PlaneCandidate& stair : stairs) {
        if (detail::fractionOnPlane(cloud, stair, p.indices, config.max_riser_m) < 0.9 || !touches(cloud, stair.indices, p.indices)) {
          continue;
        }
        stair.indices.insert(stair.indices.end(), p.indices.begin(), p.indices.end());
        joined = true;
        break;
      }
    }
    if (!joined) kept.push_back(std::move(p));
  }
  for (PlaneCandidate& stair : stairs) {
    std::sort(stair.indices.begin(), stair.indices.end());
    detail::fitPlane(cloud, &stair);
  }
  std::vector<PlaneCandidate> kept_vertical;
  for (std::size_t k = 0; k < planes->vertical.size(); ++k) {
    if (!remove_vertical[k]) kept_vertical.push_back(std::move(planes->vertical[k]));
  }
  const int found = static_cast<int>(stairs.size());
  for (PlaneCandidate& s : stairs) kept.push_back(std::move(s));
  planes->traversable.swap(kept);
  planes->vertical.swap(kept_vertical);
  // Edge points of treads and risers (blended normals) are left as clutter by region
  // growing: they belong to the flight.
  detail::absorbClutter(cloud, 0.0, config.max_riser_m * 0.6, 0, 2, planes);
  // The flights are the last `found` planes, the chained ones (which have widths) first.
  for (std::size_t f = 0; f < widths.size(); ++f) {
    PlaneCandidate& p = planes->traversable[planes->traversable.size() - static_cast<std::size_t>(found) + f];
    std::vector<int> own;
    for (int i : p.indices) {
      const bool beside = !widths[f].contains(cloud.points[static_cast<std::size_t>(i)], 1e300, 0.05, 1e300);
      (beside ? planes->clutter : own).push_back(i);
    }
    p.indices.swap(own);
    detail::fitPlane(cloud, &p);
  }
  std::sort(planes->clutter.begin(), planes->clutter.end());
  return found;
}

}  // namespace planemap::compiler
