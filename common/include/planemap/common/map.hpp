#pragma once
// The plane-graph map: what planemapc writes and the runtime reads.
// Frames: world (z up, metres); each plane has its own frame with origin at the centroid of
// its points, x along the ascent direction (any in-plane direction for level floors) and
// z along the upward unit normal.
#include <cstdint>
#include <string>
#include <vector>

#include "planemap/common/status.hpp"
#include "planemap/common/types.hpp"

namespace planemap {

enum class PlaneKind : std::uint8_t { kFloor = 0, kRamp = 1, kStair = 2 };
const char* toString(PlaneKind kind);
/// Parses "floor" / "ramp" / "stair"; false for anything else.
bool parsePlaneKind(const std::string& text, PlaneKind* kind);

/// Grid cell states (Sec. III, Fig. 3 of the paper). Stored as uint8 in the map file.
enum class CellState : std::uint8_t {
  kUnknown = 0,    ///< no point projected here
  kSafe = 1,       ///< at least one point of the plane projects here
  kInterline = 2,  ///< on a connection line to another plane
  kOverlap = 3,    ///< the other plane's region past a connection line
  kBoundary = 4,   ///< an Overlap cell next to a Safe cell
  kOccupied = 5,   ///< within the safety distance of a vertical obstacle
};
constexpr int kNumCellStates = 6;
const char* toString(CellState state);
/// True for the states the ESDF treats as obstacles: Unknown, Occupied, Boundary.
inline bool isObstacle(CellState s) {
  return s == CellState::kUnknown || s == CellState::kOccupied || s == CellState::kBoundary;
}

/// A regular grid in a plane's frame. Cell (r, c) covers
/// x in [origin.x + c*res, origin.x + (c+1)*res), y in [origin.y + r*res, origin.y + (r+1)*res).
struct PlaneGrid {
  Vec2 origin_m = Vec2::Zero();  ///< plane-frame coordinates of the corner of cell (0, 0) [m]
  double resolution_m = 0.1;     ///< cell edge length [m/cell]
  int rows = 0;                  ///< cells along plane y
  int cols = 0;                  ///< cells along plane x
  std::vector<std::uint8_t> states;  ///< rows*cols CellState values, row-major
  std::vector<float> esdf_m;         ///< rows*cols signed distances to the nearest obstacle [m]

  std::size_t size() const { return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols); }
  std::size_t index(int row, int col) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col);
  }
  CellState state(int row, int col) const { return static_cast<CellState>(states[index(row, col)]); }
  /// Centre of cell (row, col) in the plane frame [m].
  Vec2 cellCenter(int row, int col) const {
    return origin_m + resolution_m * Vec2(col + 0.5, row + 0.5);
  }
  /// Cell containing plane-frame point p; false if outside the grid.
  bool cellOf(const Vec2& p, int* row, int* col) const;
};

struct Plane {
  int id = 0;
  PlaneKind kind = PlaneKind::kFloor;
  double inclination_rad = 0.0;                       ///< angle between normal and world z [rad]
  Isometry3 world_from_plane = Isometry3::Identity();  ///< maps plane-frame points to world
  Vec2List polygon;  ///< convex boundary (expanded), counter-clockwise, plane frame [m]
  PlaneGrid grid;

  Vec3 normal() const { return world_from_plane.linear().col(2); }
  /// Offset d of the plane n.p = d in world coordinates [m].
  double offset() const { return normal().dot(world_from_plane.translation()); }
};

/// Whether the robot the map was compiled for can cross a connection line, and if not why.
enum class JoinStatus : std::uint8_t {
  kJoined = 0,      ///< a graph vertex lies on it
  kTooSteep = 1,    ///< a plane is steeper than the robot climbs
  kBlocked = 2,     ///< obstacles lie along it: no point with the clearance in both planes
  kTooNarrow = 3,   ///< nothing blocks it, but nowhere is there the clearance the robot keeps
  kPlanesPart = 4,  ///< the two planes never come within the switch gap of each other on it
};
constexpr int kNumJoinStatuses = 5;
const char* toString(JoinStatus status);

/// A connection line between two planes: both planes are traversable along it.
struct Connection {
  int plane_a = 0;
  int plane_b = 0;
  Vec3 endpoint0 = Vec3::Zero();  ///< world [m]
  Vec3 endpoint1 = Vec3::Zero();  ///< world [m]
  JoinStatus status = JoinStatus::kJoined;  ///< format 1.1; older files: joined if a vertex is on it
};

/// A graph vertex: a feasible point on a connection line.
struct GraphVertex {
  int connection = 0;          ///< index into Map::connections
  Vec3 position = Vec3::Zero();  ///< world [m]
};

/// A graph edge: an in-plane path between two vertices on the same plane.
struct GraphEdge {
  int vertex_a = 0;
  int vertex_b = 0;
  int plane = 0;       ///< index into Map::planes of the plane the path lies in
  double cost_m = 0.0;  ///< path length of the in-plane grid search [m]
};

struct MapMetadata {
  std::string frame_id = "map";
  std::string compiler_version;
  std::vector<std::string> input_sha256;  ///< hex SHA-256 of every input cloud, in input order
  std::string config_yaml;                ///< the full compiler config used
  /// Up (against gravity) in the world frame, a unit vector: the direction the compiler
  /// measured every plane's inclination from. A scan need not be levelled: the map keeps its
  /// frame and records how it is tilted. Files before format 1.1 have none: world z.
  Vec3 up = Vec3::UnitZ();
};

struct Map {
  MapMetadata meta;
  std::vector<Plane> planes;
  std::vector<Connection> connections;
  std::vector<GraphVertex> vertices;
  std::vector<GraphEdge> edges;
};

/// Bounds a map must keep. The loader checks the sizes before it allocates anything and the
/// values after reading; writeMap() and the compiler check the same. The defaults fit a large
/// real building with room to spare (2e8 cells are 1 GB of states and distances).
struct MapLimits {
  long max_planes = 100000;               ///< plane groups
  long max_cells_per_plane = 40000000;    ///< rows * cols of one grid
  long max_total_cells = 200000000;       ///< rows * cols summed over all planes
  long max_polygon_vertices = 100000;     ///< P of one polygon
  long max_connections = 1000000;         ///< C
  long max_vertices = 1000000;            ///< V
  long max_edges = 10000000;              ///< E
  long max_string_bytes = 16L << 20;      ///< any string attribute [bytes]
  long max_file_bytes = 4L << 30;         ///< the whole file, when it is read into memory to check its signature [bytes]
  double max_abs_coordinate_m = 1e7;      ///< any world or plane coordinate, UTM included [m]
  double min_resolution_m = 1e-4;         ///< grid cell edge [m]
  double max_resolution_m = 10.0;         ///< grid cell edge [m]
  double vertex_off_line_tolerance_m = 1e-3;  ///< a vertex's distance to its connection line [m]
  double inclination_tolerance_rad = 1e-3;    ///< inclination_rad against the normal's angle to up [rad]
};

/// Semantic checks that do not depend on the file, the rules of schemas/pmap_v1.md: finite
/// values within the limits, consistent sizes, in-range indices, rigid frames, known states,
/// convex counter-clockwise polygons of at least 3 distinct vertices and positive area,
/// vertices on their connection line, inclinations that agree with the normals, distances
/// within the grid's diagonal. Names the offending dataset and the rule.
Status validateMap(const Map& map, const MapLimits& limits = {});

}  // namespace planemap
