#pragma once
// Stair flights by their shape (stair_shapes.cpp), shared with the tread chains' merge
// (stair_flights.cpp): a flight's box and band, and the search for flights among the clutter.
#include <cstddef>
#include <vector>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/cloud.hpp"
#include "planemap/compiler/config.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler::detail {

/// A flight's band about its plane: the sawtooth's height and some noise [m].
inline double flightBand(const StairConfig& config) { return 0.6 * config.max_riser_m; }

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

/// How stairsFromClutter looks: the defaults are those of a scan dense enough that a tread's
/// points touch in 0.1 m cells; a sparse scan's (sparseClutterScale) grow with its spacing.
struct ClutterScale {
  double cell_m = 0.1;               ///< points in touching cells of this size are connected [m]
  double area_cell_m = kAreaCellM;   ///< areas and fill are measured on cells of this size [m]
  std::size_t min_points = 100;      ///< a flight holds at least this many points
  double sample_radius_m = 0.0;      ///< > 0: RANSAC draws a plane's 2nd and 3rd point this close to its 1st [m]
  int ransac_iterations = 300;
  std::size_t max_count_points = 0; ///< > 0: RANSAC counts a hypothesis's inliers on at most this many of a group's points
  double max_sawtooth_ratio = 0.0;   ///< > 0: a flight's points fit a staircase at most this fraction as badly as its plane (less for few points)
  double full_fill = 1.0;            ///< the fill of a surface wholly seen (below 1 where cells hold a point or two)
};

/// Stair flights whose treads region growing could not separate (normals blend over short
/// risers): connected clutter whose best plane is inclined like a stair and whose points
/// scatter about it like a sawtooth. Returns the flights' points, refitted and trimmed; their
/// points leave `clutter`.
std::vector<PlaneCandidate> stairsFromClutter(const AnalysedCloud& cloud, const StairConfig& config,
                                              const ClutterScale& scale, std::vector<int>* clutter);

/// Flights found so far (planes->traversable from `first` on) that fit a staircase clearly take
/// the clutter on their staircase that continues them past their ends without a gap longer
/// than one and a half steps. Returns the flights extended.
int extendFlightsAlongTheirStaircases(const AnalysedCloud& cloud, const StairConfig& config, std::size_t first,
                                      ClassifiedPlanes* planes);

}  // namespace planemap::compiler::detail
