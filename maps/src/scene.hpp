#pragma once
// Scene descriptions for the synthetic benchmark scenes (maps/scenes/*.yaml) and the
// generator that samples them into point clouds with ground truth.
#include <cstdint>
#include <string>
#include <vector>

#include "planemap/common/status.hpp"
#include "planemap/common/types.hpp"

namespace planemap::scenes {

/// A horizontal slab: a simple polygon, minus its holes (stairwells), extruded down by its
/// thickness.
struct SlabSpec {
  std::string name;
  Vec2List polygon;          ///< xy outline of the top surface [m]
  std::vector<Vec2List> holes;  ///< openings through the slab (simple polygons inside the outline) [m]
  double z_m = 0.0;          ///< height of the top surface [m]
  double thickness_m = 0.2;  ///< slab thickness [m]
  int storey = -1;           ///< the storey whose floor it is (-1: a landing, a platform, the yard)
};

/// True if xy lies on the slab's top: inside its outline and outside its holes.
bool slabCovers(const SlabSpec& slab, const Vec2& xy);
/// The slab's top area: outline minus holes [m^2].
double slabArea(const SlabSpec& slab);

/// A straight solid ramp (a wedge down to its foot's height) whose bottom edge lies on one
/// slab and top edge on another.
struct RampSpec {
  std::string name;
  Vec3 start = Vec3::Zero();  ///< middle of the bottom edge of the top surface [m]
  double yaw_deg = 0.0;       ///< ascent direction, from world x towards world y [deg]
  double run_m = 6.0;         ///< horizontal length [m]
  double rise_m = 1.0;        ///< height gained [m]
  double width_m = 2.0;       ///< [m]
};

/// A straight solid stair flight of `steps` risers, with handrails on both sides if asked.
/// Riser k stands at k*run_m along the ascent direction, from k*rise_m to (k+1)*rise_m;
/// the flight ends on the slab at height steps*rise_m that starts at (steps-1)*run_m.
struct StairSpec {
  std::string name;
  Vec3 start = Vec3::Zero();  ///< foot of the first riser, middle of its width [m]
  double yaw_deg = 0.0;       ///< ascent direction [deg]
  int steps = 10;             ///< number of risers
  double rise_m = 0.17;       ///< riser height [m]
  double run_m = 0.28;        ///< tread depth [m]
  double width_m = 1.6;       ///< [m]
  bool handrails = true;
};

/// A vertical wall from `from` to `to` standing on height z_m.
struct WallSpec {
  std::string name;
  Vec2 from = Vec2::Zero(), to = Vec2::Zero();
  double z_m = 0.0;
  double height_m = 2.5;
  double thickness_m = 0.2;
};

/// An axis-aligned box obstacle (furniture, a beam overhead, a blocked doorway).
struct BoxSpec {
  std::string name;
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();
};

struct QuerySpec {
  std::string name;
  Eigen::Vector4d start = Eigen::Vector4d::Zero();  ///< x, y, z [m], yaw [rad]
  Eigen::Vector4d goal = Eigen::Vector4d::Zero();
  int start_storey = -1, goal_storey = -1;  ///< the storeys they stand on (-1: not said)
};

/// A storey of a building: the height of its floor's top surface.
struct StoreySpec {
  std::string name;
  double z_m = 0.0;
};

struct Scene {
  std::string name;
  std::string description;
  double density_per_m2 = 200.0;  ///< default sampling density [points/m^2]
  double noise_m = 0.01;          ///< default Gaussian noise sigma [m]
  std::vector<SlabSpec> slabs;
  std::vector<RampSpec> ramps;
  std::vector<StairSpec> stairs;
  std::vector<WallSpec> walls;
  std::vector<BoxSpec> boxes;
  std::vector<QuerySpec> queries;
  std::vector<StoreySpec> storeys;  ///< for generated buildings; empty for the described scenes
};

/// Parses and checks a scene description (YAML text). `source` names it in messages.
Status parseScene(const std::string& yaml_text, const std::string& source, Scene* scene);

/// Names of the scenes compiled into the generator, and their YAML text.
std::vector<std::string> builtinSceneNames();
bool builtinSceneText(const std::string& name, std::string* yaml_text);

// ------------------------------------------------------------------ ground truth

struct TruthPlane {
  std::string name;
  int storey = -1;           ///< the storey it is the floor of (-1: not a storey's floor)
  std::string kind;          ///< floor | ramp | stair
  Vec3 normal = Vec3::UnitZ();  ///< unit, pointing up
  double offset_m = 0.0;     ///< normal . p = offset for points p on the plane [m]
  Vec3List polygon;          ///< outline in world coordinates [m]
  std::vector<Vec3List> holes;  ///< openings in it (stairwells) [m]
  Vec3 ascent = Vec3::Zero();  ///< unit ascent direction; zero for floors
  double area_m2 = 0.0;      ///< traversable area (outline minus what stands on it and the stairs' half-tread strips) [m^2]
  double inclination_deg = 0.0;  ///< angle of the normal to up [deg]
  /// Fraction of its surface a scan saw (1 without occlusion; filled by sampleScene's
  /// visibility pass). A plane the scan barely saw cannot be asked of the compiler.
  double observed_fraction = 1.0;
};

struct TruthConnection {
  int plane_a = 0, plane_b = 0;
  Vec3 endpoint0 = Vec3::Zero(), endpoint1 = Vec3::Zero();
  /// A robot with the default configuration can cross it (the plane is no steeper than it
  /// climbs, and wide enough for it); otherwise `why` says what stops it.
  bool crossable = true;
  std::string why;
};

/// What the ground truth assumes of the robot: the compiler's and planner's defaults.
struct TruthRobot {
  double max_slope_deg = 35.0;      ///< steepest ramp or stair it climbs [deg]
  double safety_distance_m = 0.3;   ///< clearance it keeps from obstacles [m]
  double grid_resolution_m = 0.1;   ///< the map's cell size, which the clearance is measured on [m]
};

/// A vertical obstacle as an oriented box: the walls, posts and rails, and box obstacles.
struct TruthObstacle {
  std::string name;
  std::string kind;  ///< wall | box | handrail
  Vec3 center = Vec3::Zero();
  Mat3 axes = Mat3::Identity();  ///< columns: unit box axes
  Vec3 half_extent_m = Vec3::Zero();
};

/// Whether a query's goal can be reached from its start through crossable connections.
struct TruthQuery {
  std::string name;
  Eigen::Vector4d start = Eigen::Vector4d::Zero();  ///< x, y, z [m], yaw [rad], in the cloud's frame
  Eigen::Vector4d goal = Eigen::Vector4d::Zero();
  int start_storey = -1, goal_storey = -1;
  bool reachable = true;
  std::vector<int> planes;  ///< a shortest plane sequence (by count), empty if unreachable
};

struct GroundTruth {
  std::vector<TruthPlane> planes;
  std::vector<TruthConnection> connections;
  std::vector<TruthObstacle> obstacles;
  std::vector<TruthQuery> queries;  ///< one per scene query, in order
  /// The cloud's frame: points, planes, connections, obstacles and queries are written in it
  /// (cloud = cloud_from_scene * scene; identity for the described scenes). Up is its z axis
  /// rotated: cloud_from_scene.linear().col(2).
  Isometry3 cloud_from_scene = Isometry3::Identity();
};

/// Derives the traversable planes and their connections from the scene's geometry, and which
/// queries are reachable. Fails (naming the element) if a ramp or stair end does not rest on
/// a slab, or a query does not stand on a plane.
Status computeGroundTruth(const Scene& scene, GroundTruth* truth, const TruthRobot& robot = {});

/// The index of the truth plane under a point (on it within 5 cm, inside its outline and
/// outside its holes; of several, the nearest), or -1.
int truthPlaneAt(const GroundTruth& truth, const Vec3& p);

/// Points on a lattice of `spacing_m` inside the plane's outline and outside its holes (at
/// least its centroid), for matching planes found in a cloud with the truth.
Vec3List truthPlaneSamples(const TruthPlane& plane, double spacing_m);

/// Moves the truth into another frame (planes, connections, obstacles, query poses) and
/// records it: truth->cloud_from_scene = cloud_from_scene * truth->cloud_from_scene.
void transformGroundTruth(const Isometry3& cloud_from_scene, GroundTruth* truth);

// ------------------------------------------------------------------ sampling

struct SampleConfig {
  double density_per_m2 = 200.0;  ///< points per square metre of surface
  double noise_m = 0.01;          ///< Gaussian noise sigma per coordinate [m]
  std::uint64_t seed = 1;
  /// Scan positions. Empty: every surface is sampled (no occlusion). Otherwise a point is
  /// kept only if one of these sees it: in range and with no solid in between.
  Vec3List sensor_path;
  double sensor_range_m = 25.0;   ///< how far the scanner sees [m]
  double outlier_fraction = 0.0;  ///< this fraction of points again, scattered in the bounding box
  /// The cloud's frame (a tilt from gravity and a translation far from the origin); applied
  /// to every point after sampling.
  Isometry3 cloud_from_scene = Isometry3::Identity();
};

/// What a scan saw: per truth plane, the fraction of its sampled surface that was visible.
struct SampleStats {
  std::size_t candidates = 0;  ///< surface points before occlusion
  std::size_t occluded = 0;    ///< of those, seen from no sensor position
  std::size_t outliers = 0;
};

/// Samples every visible surface of the scene (slab tops and undersides, ramp and stair
/// surfaces, walls, handrails, boxes). Deterministic for a given seed. With a truth, fills its
/// planes' observed_fraction.
Status sampleScene(const Scene& scene, const SampleConfig& config, std::vector<Eigen::Vector3f>* points,
                   GroundTruth* truth = nullptr, SampleStats* stats = nullptr);

// ------------------------------------------------------------------ output

/// Writes binary little-endian PCD (x y z float32), atomically.
Status writePcdBinary(const std::string& path, const std::vector<Eigen::Vector3f>& points);
/// Writes binary little-endian PLY (vertex x y z float32), atomically.
Status writePlyBinary(const std::string& path, const std::vector<Eigen::Vector3f>& points);
/// Writes "x y z" text lines (mm precision), atomically.
Status writeXyzText(const std::string& path, const std::vector<Eigen::Vector3f>& points);
/// The ground truth (and the run's parameters) as JSON text.
std::string groundTruthJson(const Scene& scene, const GroundTruth& truth, const SampleConfig& config,
                            std::size_t num_points);
/// Writes text to a file atomically.
Status writeTextFile(const std::string& path, const std::string& text);

}  // namespace planemap::scenes
