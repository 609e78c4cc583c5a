// Stage 3b (Merge, Sec. III): the treads and risers of each stair flight become one inclined
// stair plane. Two ways find a flight: a chain of level treads rising step by step (treads
// from region growing, or level patches of the points it left unsegmented; stair_chains.cpp),
// and, for flights whose steps are too blurred for either, a stair-like plane fitted to the
// connected clutter (stair_shapes.cpp).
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
#include "stair_shapes.hpp"

namespace planemap::compiler {
namespace {
using detail::cellIndex;
using detail::ClutterScale;
using detail::cellKey;
using detail::FlightBox;
using detail::flightBand;
using detail::kAreaCellM;
using detail::kDeg;
using detail::minorHorizontalExtent;
using detail::stairsFromClutter;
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
  for (PlaneCandidate& st : stairs) absorbInBox(cloud, 0.05, flightBand(config), &st, &pool);
  // 2. Stair-like planes in what is left.
  for (PlaneCandidate& st : stairsFromClutter(cloud, config, ClutterScale{}, &pool)) stairs.push_back(std::move(st));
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
  detail::absorbClutter(cloud, 0.0, flightBand(config), 0, 2, planes);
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
  detail::extendFlightsAlongTheirStaircases(cloud, config, planes->traversable.size() - static_cast<std::size_t>(found), planes);
  std::sort(planes->clutter.begin(), planes->clutter.end());
  return found;
}

}  // namespace planemap::compiler
