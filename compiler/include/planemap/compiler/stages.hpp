#pragma once
// The stages of Alg. 1, each a function over plain data with its own config struct. No stage
// reads files or knows the command line. The pipeline (pipeline.hpp) runs them in order.
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/compiler/cloud.hpp"
#include "planemap/compiler/config.hpp"

namespace planemap::compiler {

/// Voxel downsampling, statistical outlier removal and normals (PCL).
Status preanalyse(const PointCloud& in, const PreanalyseConfig& config, AnalysedCloud* out);

/// The levelled frame the pipeline compiles in: z against gravity, near the origin.
struct LevelFrame {
  Vec3 up = Vec3::UnitZ();                            ///< up in the cloud's frame
  Isometry3 cloud_from_level = Isometry3::Identity();
  double tilt_deg = 0.0;                              ///< up's angle from the cloud's z [deg]
  bool estimated = false;                             ///< from the cloud (else given, or too few level surfaces)
};
/// gravity.up is "auto" or a direction within 60 deg of the cloud's z.
Status checkGravityConfig(const GravityConfig& config);
/// Estimates up from the planes of the large level segments (or takes the configured one) and
/// rotates the cloud's points and normals into the levelled frame.
Status levelCloud(const GravityConfig& config, const Segments& segments, AnalysedCloud* cloud, LevelFrame* frame);
/// Moves a map compiled in the levelled frame back into the cloud's frame and records up.
void mapToCloudFrame(const LevelFrame& frame, Map* map);

/// Region growing on normals (PCL RegionGrowing).
Status segmentRegions(const AnalysedCloud& cloud, const SegmentConfig& config, Segments* out);

/// Fits a plane to every segment and sorts them into traversable, vertical and clutter.
Status classifyPlanes(const AnalysedCloud& cloud, const Segments& segments, const ClassifyConfig& config,
                      ClassifiedPlanes* out);

/// Ramps of a height-quantised cloud (a voxel map): chains of terraces one quantum apart are
/// cut into inclined planar pieces (a curved ramp becomes connected planes). Does nothing
/// when the heights are not quantised.
struct TerraceCounts {
  double quantum_m = 0.0;  ///< the height lattice's step, 0 when the cloud is not quantised
  int terraces = 0;
  int chains = 0;
  int pieces = 0;
};
TerraceCounts mergeTerraceRamps(const AnalysedCloud& cloud, const TerraceConfig& config, const ClassifyConfig& classify,
                                ClassifiedPlanes* planes);

/// Merges the treads (and risers) of each stair flight into one inclined stair plane.
/// Returns the number of flights found.
int mergeStairs(const AnalysedCloud& cloud, const StairConfig& stairs,
                ClassifiedPlanes* planes);

/// Finds level surfaces among the clutter by height alone: per column of the configured width,
/// the clutter points' heights split into layers where they leave a gap of height_tol_m, thin
/// layers of neighbouring columns within height_tol_m of each other joined; a joined layer of
/// min_points or more, level, as large and as wide as classify asks, becomes a floor plane. On
/// a sparse scan a slab's top and underside share each point's neighbourhood, so the floor's
/// normals are blurred and region growing leaves it as clutter. Returns the planes found.
int recoverLevelLayers(const AnalysedCloud& cloud, const LayerConfig& config, const ClassifyConfig& classify,
                       ClassifiedPlanes* planes);

/// Stair flights among the clutter left once the level layers are taken, by shape alone: on a
/// sparse scan a tread holds a few points, so no step is seen, but a flight's points still lie
/// in a band about an inclined plane and on a staircase's sawtooth within it. Connected
/// clutter (cells twice the median spacing) whose plane is 15-50 deg, with the area and fill
/// of `stairs` and whose offsets fit a staircase of its risers and treads at most 0.6 times as
/// badly as the plane, becomes a stair plane. Returns the flights found.
int recoverSparseFlights(const AnalysedCloud& cloud, const StairConfig& config, ClassifiedPlanes* planes);

/// Ramp creases: for each ramp and floor whose planes cross, the ramp's points within the
/// crease height of the floor's plane that lie along the crease line beyond the width of the
/// ramp's points just above it leave the ramp, if some of them join the floor's points by
/// chains of points within `adjacency_m` (or 1.5 median spacings): those go to the floor, the
/// rest are dropped. Returns the points given to floors.
int trimRampCreases(const AnalysedCloud& cloud, const CreaseConfig& config, double adjacency_m, ClassifiedPlanes* planes);

/// Merges coplanar adjacent traversable planes; then drops slab undersides (of two close
/// parallel planes the lower, when the upper covers it). Returns planes merged and dropped.
struct MergeCounts {
  int merged = 0;
  int dropped_undersides = 0;
};
MergeCounts mergePlanes(const AnalysedCloud& cloud, const MergeConfig& config, const ClassifyConfig& classify,
                        ClassifiedPlanes* planes);

/// Places each traversable plane in its frame and computes its expanded convex boundary (CGAL).
Status computeBoundaries(const AnalysedCloud& cloud, const std::vector<PlaneCandidate>& planes,
                         const BoundaryConfig& config, std::vector<PlaneGeometry>* out);

/// Connection lines from pairwise intersections of the planes' polygons.
std::vector<Connection> connectPlanes(const std::vector<PlaneGeometry>& planes, const ConnectConfig& config);

/// A stair's polygon grown (convex hull) to take in its connection lines where they lie beyond
/// it (its top and foot lines, up to ConnectConfig::stair_reach_m out), so that its grid holds
/// them.
void reachConnectionLines(const std::vector<Connection>& connections, std::vector<PlaneGeometry>* planes);

/// Drops the ceilings among the level planes: those whose obstacle points within the contact
/// band (contact_min_m to contact_max_m off the plane, over its footprint) lie below it, at
/// least min_contact_points and below_ratio times as many as above. They become clutter, and
/// their heights are appended to `heights`. Returns the number dropped.
int dropCeilingsByContact(const AnalysedCloud& cloud, const CeilingConfig& config, ClassifiedPlanes* planes,
                          std::vector<double>* heights = nullptr);

/// Drops ceilings seen from below (level planes with no connection, a traversable plane below
/// them 1.5 to 6 m down under most of their area, and nothing standing on them) and stair
/// planes connected to nothing; and unconnected level pieces, with nothing on them, at the
/// height of a dropped ceiling or one in `ceiling_heights`. Connection indices are remapped.
/// Returns the number dropped.
int dropCeilings(std::vector<PlaneGeometry>* planes, std::vector<Connection>* connections, const ObstaclePoints& obstacles,
                 const RobotConfig& robot, const std::vector<double>& ceiling_heights = {});

/// Obstacle points: alpha-shape boundaries of vertical planes (CGAL) and all clutter points.
Status obstaclePoints(const AnalysedCloud& cloud, const ClassifiedPlanes& planes, const GridConfig& config,
                      ObstaclePoints* out);

/// The state grid of every plane: Unknown, Safe, Interline, Overlap, Boundary, Occupied.
Status rasterisePlanes(const std::vector<PlaneGeometry>& planes, const std::vector<Connection>& connections,
                       const ObstaclePoints& obstacles, const GridConfig& grid, const RobotConfig& robot,
                       std::vector<PlaneGrid>* out);

/// Exact signed Euclidean distance transform of a grid, with Unknown, Occupied and Boundary
/// cells as obstacles; distances between cell centres [m], negative inside obstacles.
void computeEsdf(PlaneGrid* grid);

/// The plane graph: a feasible vertex per connection line, edges from in-plane grid search.
struct GraphStats {
  int connections_without_vertex = 0;  ///< no feasible point on the line (blocked, or the planes never meet)
  int connections_too_steep = 0;       ///< a plane steeper than robot.max_slope_deg
};
GraphStats buildPlaneGraph(Map* map, const GraphConfig& config, const RobotConfig& robot);

}  // namespace planemap::compiler
