#pragma once
// Internal helpers of the plane stages: least-squares plane fits, projected areas and a
// voxel hash for adjacency between point sets.
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "planemap/compiler/cloud.hpp"

namespace planemap::compiler::detail {

constexpr double kDeg = M_PI / 180.0;  ///< one degree [rad]
constexpr double kAreaCellM = 0.1;     ///< cell on which the plane stages measure projected areas [m]

/// Fits a plane to the points (PCA): normal (upward), centroid, rms and inclination.
void fitPlane(const AnalysedCloud& cloud, PlaneCandidate* plane);

/// Area covered by the points projected into the plane, counted on cells of `cell_m` [m^2].
double projectedArea(const AnalysedCloud& cloud, const PlaneCandidate& plane, double cell_m);

/// Integer key of a 3D cell.
std::int64_t cellKey(int x, int y, int z);
inline int cellIndex(double v, double cell) { return static_cast<int>(std::floor(v / cell)); }
/// The cell coordinates packed by cellKey.
void cellCoords(std::int64_t key, int* x, int* y, int* z);

/// Height (world z) spanned by the points [m].
double heightSpan(const AnalysedCloud& cloud, const std::vector<int>& idx);

/// Extent of the points' xy projection along their minor horizontal axis [m].
double minorHorizontalExtent(const AnalysedCloud& cloud, const std::vector<int>& idx);

/// Standard deviation of the points' heights [m].
double heightStdDev(const AnalysedCloud& cloud, const std::vector<int>& idx);

/// Median distance from a point to its nearest neighbour (over every 16th point) [m].
double medianSpacing(const AnalysedCloud& cloud);

/// Pairs of labels whose points come within about `cell_m` of each other.
/// labels[i] is the label of point i or -1.
std::vector<std::pair<int, int>> adjacentLabels(const AnalysedCloud& cloud, const std::vector<int>& labels,
                                                double cell_m);

/// Moves the points that lie on one of the planes into it: points within the plane's
/// footprint (0.1 m cells) grown by the reach and within the tolerance of the plane, each to
/// the nearest such plane; stair planes use the stair tolerance and reach. What no plane takes
/// stays in `points`.
void absorbPoints(const AnalysedCloud& cloud, double floor_tol_m, double stair_tol_m, int reach_cells,
                  int stair_reach_cells, std::vector<PlaneCandidate>* planes, std::vector<int>* points);

/// absorbPoints from the clutter into the traversable planes.
void absorbClutter(const AnalysedCloud& cloud, double floor_tol_m, double stair_tol_m, int reach_cells,
                   int stair_reach_cells, ClassifiedPlanes* planes);

/// Fraction of the points within `tolerance_m` of the plane.
double fractionOnPlane(const AnalysedCloud& cloud, const PlaneCandidate& plane, const std::vector<int>& idx,
                       double tolerance_m);

/// Removes from `points` every point of the planes.
void removePointsOf(const std::vector<PlaneCandidate>& planes, std::size_t num_points, std::vector<int>* points);

/// Union-find over n items.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n);
  int find(int i);
  void unite(int a, int b);

 private:
  std::vector<int> parent_;
};

}  // namespace planemap::compiler::detail
