#pragma once
// Configuration of every compiler stage: one struct per stage, defaults in the struct,
// units in the names. YAML reading and validation live in config_yaml.hpp alone.
#include <string>

namespace planemap::compiler {

/// The robot the map is compiled for (what it can pass under and how far it keeps off).
struct RobotConfig {
  double height_m = 0.7;             ///< obstacles lower than this above a plane block it [m]
  double safety_distance_m = 0.3;    ///< ESDF distance a vertex or edge path keeps from obstacles [m]
  double max_slope_deg = 35.0;       ///< the steepest ramp or stair it climbs: steeper planes stay in the map, unconnected [deg]
};

struct PreanalyseConfig {
  double voxel_size_m = 0.05;        ///< voxel-grid downsampling leaf size [m]
  int outlier_neighbours = 12;       ///< statistical outlier removal: neighbours per point
  double outlier_stddev = 3.0;       ///< ... points beyond mean + this * stddev are dropped
  int normal_neighbours = 16;        ///< neighbours for normal estimation (k nearest)
  int graph_neighbours = 20;         ///< k nearest kept per point for normals and region growing
};

/// Which way is up (the cloud's frame need not be levelled).
struct GravityConfig {
  std::string up = "auto";           ///< "auto": estimated from the level surfaces; or the cloud's up as "x,y,z"
  double search_deg = 15.0;          ///< the estimate looks for level surfaces within this of the cloud's z [deg]
  double refine_deg = 1.0;           ///< ... and takes the direction most of their points share within this [deg]
  int min_segment_points = 200;      ///< segments with fewer points do not vote
  double min_tilt_deg = 0.02;        ///< a smaller tilt is below the estimate's accuracy: the cloud's z is kept [deg]
  double recentre_beyond_m = 1000.0; ///< a cloud whose centre lies farther than this from the origin is compiled near it [m]
};

struct SegmentConfig {
  double smoothness_deg = 6.0;       ///< region growing: max normal angle between neighbours [deg]
  double curvature_threshold = 0.05; ///< points above this curvature do not seed growth
  int neighbours = 20;               ///< neighbours considered per point
  int min_cluster_points = 30;       ///< smaller clusters become clutter
  double residual_m = 0.05;          ///< neighbours farther than this off the seed's tangent plane do not grow [m]
  double layer_gap_m = 0.06;         ///< regions are split where their points leave a gap this wide along the normal [m]
};

struct ClassifyConfig {
  double max_traversable_deg = 35.0;  ///< planes inclined up to this are traversable [deg]
  double min_vertical_deg = 60.0;     ///< planes inclined at least this are vertical obstacles [deg]
  double max_plane_rms_m = 0.05;      ///< segments fitting their plane worse than this are clutter [m]
  double min_plane_area_m2 = 1.0;     ///< traversable planes smaller than this are clutter [m^2]
  double min_landing_area_m2 = 0.3;   ///< ... but a level plane at a stair flight's end (a landing) from this [m^2]
  double min_plane_width_m = 0.5;     ///< traversable planes narrower than this are clutter (wall tops) [m]
  double floor_max_deg = 3.0;         ///< traversable planes flatter than this are floors, else ramps [deg]
};

/// Ramps of height-quantised clouds (voxel maps), read from terraces one quantum high.
struct TerraceConfig {
  double max_quantum_m = 0.5;         ///< height lattices with steps up to this are a voxel map's (0 turns the stage off) [m]
  double min_quantum_m = 0.03;        ///< ... and at least this (an 8-bit height image's steps are finer) [m]
  double min_quantised_fraction = 0.95; ///< the cloud is quantised when this fraction of its points lie on the lattice
  double normal_deg = 40.0;           ///< terrace points have normals this close to vertical [deg]
  double min_step_length_m = 0.8;     ///< consecutive terraces share a step at least this long [m]
  double min_tread_cells = 6.0;       ///< a ramp's terraces are at least this many lattice cells deep (steeper ones are stairs)
  double min_helix_tread_cells = 3.0; ///< ... a helix's (a chain that turns) at least this many (0 turns helices off)
  double min_helix_turn_deg = 90.0;   ///< a chain whose heading turns this far in all is a helix [deg]
  double helix_keep_fraction = 0.8;   ///< a helix's piece may leave out the fringe a plane does not follow, keeping this fraction (1: all)
  double max_tread_depth_m = 8.0;     ///< a terrace deeper than this is a floor or a landing, not a step of a ramp [m]
  double centre_tolerance = 0.25;     ///< a piece's terraces lie this fraction of a quantum from its plane on average
  double surface_tolerance = 0.5;     ///< ... and every point within half a quantum (the staircase) plus this fraction of one
};

struct StairConfig {
  double max_tread_depth_m = 0.6;     ///< treads: horizontal segments at most this deep [m]
  double min_riser_m = 0.05;          ///< height difference of adjacent treads, at least [m]
  double max_riser_m = 0.25;          ///< ... and at most [m]
  double max_tread_gap_m = 0.2;       ///< horizontal gap between adjacent treads, at most [m]
  double tread_normal_deg = 40.0;     ///< unsegmented points with normals this close to vertical may be tread points [deg]
  double tread_height_tol_m = 0.04;   ///< points of one tread lie within this of their neighbours' height [m]
  int min_treads = 3;                 ///< a flight has at least this many treads
  int min_median_tread_points = 30;   ///< ... and a flight chained from level patches a median step of at least this many points ...
  double min_step_area_m2 = 0.15;     ///< ... or, on a scan too sparse for that, of as many as this area holds at the density its median point spacing implies [m^2]
  double min_flight_area_m2 = 1.0;    ///< a flight covers at least this much [m^2]
  double min_fill_ratio = 0.6;        ///< ... and fills this fraction of its bounding rectangle
};

struct MergeConfig {
  double coplanar_angle_deg = 5.0;    ///< planes whose normals differ less than this ...
  double coplanar_offset_m = 0.06;    ///< ... and whose offsets differ less than this ...
  double adjacency_m = 0.15;          ///< ... and whose points come this close, are merged [m]
  double floor_gap_spacings = 12.0;   ///< coplanar floors are merged across gaps up to this many point spacings (a sparse storey's rooms)
  double max_slab_thickness_m = 0.45; ///< a plane with another this close above it ...
  double thickness_cover = 0.5;       ///< ... covering this fraction of it, is a slab's underside
};

/// Level layers: level surfaces that region growing could not grow because their normals are
/// blurred (a slab's top and underside within one neighbourhood on a sparse scan), found again
/// among the clutter by height alone.
struct LayerConfig {
  double cell_spacings = 4.0;         ///< columns this many median point spacings wide ...
  double min_cell_m = 0.15;           ///< ... and at least this wide [m]
  double height_tol_m = 0.05;         ///< points of one column this close in height form a layer; neighbouring columns' layers this close join [m]
  int min_points = 30;                ///< a layer needs this many points (and classify's area and width) to become a floor
};

/// Ceilings: walls stand on a floor and end at a ceiling.
struct CeilingConfig {
  double contact_min_m = 0.03;       ///< obstacle points this far or farther off a level plane ... [m]
  double contact_max_m = 0.12;       ///< ... and at most this far (less than a slab's thickness) touch it [m]
  int min_contact_points = 20;       ///< a plane touched from below by at least this many ...
  double below_ratio = 3.0;          ///< ... and this many times more than from above is a ceiling
};

/// Ramp creases: where a ramp meets a floor, the floor's points along the crease line lie on
/// both planes, and region growing gives the ramp a strip of them along the whole line, wider
/// than the ramp (its boundary, its connection line and the floor's obstacle ring then reach
/// past the ramp's sides and can close a passage beside it). The ramp keeps the crease points
/// only over the width its points have just above the crease.
struct CreaseConfig {
  double min_height_m = 0.04;      ///< a ramp point closer than this to a floor's plane (or noise_factor times the floor's RMS, if more) is a crease point [m]
  double noise_factor = 3.0;       ///< ... see min_height_m
  double band_length_m = 0.6;      ///< the ramp's width at the crease: that of its points from that height on, this much further along its ascent [m]
  int min_band_points = 10;        ///< a crease is trimmed only where that band holds at least this many points
  double margin_m = 0.1;           ///< crease points up to this far beyond the band's width stay with the ramp [m]
};

struct BoundaryConfig {
  double expansion_m = 0.25;          ///< convex boundary pushed outward by this [m]
};

struct ConnectConfig {
  double min_angle_deg = 4.0;         ///< planes closer to parallel than this do not connect [deg]
  double min_length_m = 0.4;          ///< shorter connection lines are dropped [m]
  double max_stair_turn_deg = 30.0;   ///< two stair planes connect only if their ascents agree this well (pieces of one flight) [deg]
  double max_point_distance_m = 0.35; ///< a connection needs points of both planes this close to it [m]
  double stair_reach_m = 0.35;        ///< a stair's line may lie this far beyond its polygon, while its points stay within max_point_distance_m of it (its plane runs through its risers' middles; its top and foot lines lie at the floor's edge, short of which its points end) [m]
  double seam_min_inclination_deg = 3.0; ///< two planes, one inclined at least this, that do not meet in a crease ...
  double seam_height_tol_m = 0.1;     ///< ... join along the seam where their points meet if their heights there agree this well [m]
};

struct GridConfig {
  double resolution_m = 0.1;          ///< cell size [m]
  int fill_holes_cells = 1;           ///< morphological closing radius for the Safe mask, at least [cells]
  double sparse_occupancy = 0.3;      ///< a plane is sparse where fewer than this fraction of the cells next to its points hold points ...
  double fill_gain_fraction = 0.02;   ///< ... then its closing grows past the steps that make this fraction of the plane more Safe
  double max_fill_m = 1.0;            ///< ... up to this radius [m]
  double overlap_depth_m = 1.0;       ///< how far past a connection line Overlap is marked [m]
  double line_fill_m = 0.6;           ///< Unknown cells this close to a line on the plane's own side become Safe [m]
  double alpha_m = 0.15;              ///< alpha-shape radius for vertical planes' boundaries [m]
  double obstacle_floor_m = -0.05;    ///< wall boundary points lower than this above a plane are ignored [m]
  double bump_height_m = 0.06;        ///< loose clutter points lower than this above a plane are bumps, not obstacles [m]
  int min_clutter_points = 2;         ///< a cell is Occupied by loose clutter only with at least this many of its points
};

struct GraphConfig {
  double vertex_step_m = 0.05;        ///< step when searching a feasible vertex along a line [m]
  double max_switch_gap_m = 0.005;    ///< a vertex lies where the two planes are at most this apart (a seam's pieces part towards its ends) [m]
};

struct CompilerConfig {
  std::string frame_id = "map";
  RobotConfig robot;
  PreanalyseConfig preanalyse;
  GravityConfig gravity;
  SegmentConfig segment;
  ClassifyConfig classify;
  TerraceConfig terraces;
  StairConfig stairs;
  LayerConfig layers;
  MergeConfig merge;
  CeilingConfig ceilings;
  CreaseConfig creases;
  BoundaryConfig boundary;
  ConnectConfig connect;
  GridConfig grid;
  GraphConfig graph;
};

}  // namespace planemap::compiler
