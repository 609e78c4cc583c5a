#pragma once
// Scene descriptions for the synthetic benchmark scenes (maps/scenes/*.yaml) and the
// generator that samples them into point clouds with ground truth.
#include <cstdint>
#include <string>
#include <vector>

#include "planemap/common/status.hpp"
#include "planemap/common/types.hpp"

namespace planemap::scenes {

/// A horizontal slab: a simple polygon extruded down by its thickness.
struct SlabSpec {
  std::string name;
  Vec2List polygon;          ///< xy outline of the top surface [m]
  double z_m = 0.0;          ///< height of the top surface [m]
  double thickness_m = 0.2;  ///< slab thickness [m]
};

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
};

/// Parses and checks a scene description (YAML text). `source` names it in messages.
Status parseScene(const std::string& yaml_text, const std::string& source, Scene* scene);

/// Names of the scenes compiled into the generator, and their YAML text.
std::vector<std::string> builtinSceneNames();
bool builtinSceneText(const std::string& name, std::string* yaml_text);

// ------------------------------------------------------------------ ground truth

struct TruthPlane {
  std::string name;
  std::string kind;          ///< floor | ramp | stair
  Vec3 normal = Vec3::UnitZ();  ///< unit, pointing up
  double offset_m = 0.0;     ///< normal . p = offset for points p on the plane [m]
  Vec3List polygon;          ///< outline in world coordinates [m]
  Vec3 ascent = Vec3::Zero();  ///< unit ascent direction; zero for floors
  double area_m2 = 0.0;      ///< traversable area (outline minus what stands on it and the stairs' half-tread strips) [m^2]
};

struct TruthConnection {
  int plane_a = 0, plane_b = 0;
  Vec3 endpoint0 = Vec3::Zero(), endpoint1 = Vec3::Zero();
};

/// A vertical obstacle as an oriented box: the walls, posts and rails, and box obstacles.
struct TruthObstacle {
  std::string name;
  std::string kind;  ///< wall | box | handrail
  Vec3 center = Vec3::Zero();
  Mat3 axes = Mat3::Identity();  ///< columns: unit box axes
  Vec3 half_extent_m = Vec3::Zero();
};

struct GroundTruth {
  std::vector<TruthPlane> planes;
  std::vector<TruthConnection> connections;
  std::vector<TruthObstacle> obstacles;
};

/// Derives the traversable planes and their connections from the scene's geometry.
/// Fails (naming the element) if a ramp or stair end does not rest on a slab.
Status computeGroundTruth(const Scene& scene, GroundTruth* truth);

// ------------------------------------------------------------------ sampling

struct SampleConfig {
  double density_per_m2 = 200.0;  ///< points per square metre of surface
  double noise_m = 0.01;          ///< Gaussian noise sigma per coordinate [m]
  std::uint64_t seed = 1;
};

/// Samples every visible surface of the scene (slab tops and undersides, ramp and stair
/// surfaces, walls, handrails, boxes). Deterministic for a given seed.
Status sampleScene(const Scene& scene, const SampleConfig& config, std::vector<Eigen::Vector3f>* points);

// ------------------------------------------------------------------ output

/// Writes binary little-endian PCD (x y z float32), atomically.
Status writePcdBinary(const std::string& path, const std::vector<Eigen::Vector3f>& points);
/// Writes binary little-endian PLY (vertex x y z float32), atomically.
Status writePlyBinary(const std::string& path, const std::vector<Eigen::Vector3f>& points);
/// The ground truth (and the run's parameters) as JSON text.
std::string groundTruthJson(const Scene& scene, const GroundTruth& truth, const SampleConfig& config,
                            std::size_t num_points);
/// Writes text to a file atomically.
Status writeTextFile(const std::string& path, const std::string& text);

}  // namespace planemap::scenes
