#pragma once
// Pictures of a map: per plane, its state grid and its ESDF as PNG, with the plane's id and
// kind in the title, a colour legend and a scale bar in metres.
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/compiler/trajectory_file.hpp"

namespace planemap::compiler {

struct RenderConfig {
  int max_image_px = 900;        ///< the longer side of a grid image is at most this [px]
  double esdf_max_m = 2.0;       ///< ESDF colours saturate at this distance [m]
  int overview_width_px = 1400;  ///< the 3D overview picture [px]
  int overview_height_px = 1000;
  double overview_azimuth_rad = -0.6;   ///< view direction around world z
  double overview_elevation_rad = 0.75;  ///< view direction above the horizon
  int plot_width_px = 1200;      ///< the speed plot [px]
  int plot_height_px = 800;
};

/// Pixel layout of a plane image: cell (row, col) covers the square at
/// (margin + col * scale, top + (rows - 1 - row) * scale), so plane +y points up.
struct GridImageLayout {
  int scale_px = 1;  ///< pixels per cell
  int margin_px = 20;
  int top_px = 60;   ///< the title's height
  int width_px = 0, height_px = 0;
  /// Centre pixel of cell (row, col).
  void cellCenterPx(const PlaneGrid& grid, int row, int col, int* x, int* y) const;
};
GridImageLayout gridImageLayout(const PlaneGrid& grid, const RenderConfig& config);

/// BGR colour of each cell state in the state images.
void stateColour(CellState s, unsigned char bgr[3]);

/// Writes DIR/plane_NN_states.png and DIR/plane_NN_esdf.png for every plane.
Status renderPlaneImages(const Map& map, const std::string& dir, const RenderConfig& config,
                         std::vector<std::string>* written);

/// The cells a robot drives on: Safe and Interline.
inline bool isDrivable(CellState s) { return s == CellState::kSafe || s == CellState::kInterline; }

/// A plane's drivable cells as a triangle mesh in world coordinates: cell corners shared, two
/// triangles (three indices each) per cell.
struct CellMesh {
  Vec3List vertices;
  std::vector<int> triangles;
};
CellMesh drivableMesh(const Plane& plane);

/// BGR colour of a plane kind (overview and planes.ply).
void kindColour(PlaneKind kind, unsigned char bgr[3]);
/// BGR colour of a speed between 0 and v_max (trajectory in the overview and trajectory.ply).
void speedColour(double v, double v_max, unsigned char bgr[3]);
/// BGR viridis colour of an ESDF value (dark grey for obstacles).
void esdfColour(double d, double d_max, unsigned char bgr[3]);

/// The overview's fixed oblique orthographic view: world point -> pixel, fitted to the map.
struct OverviewLayout {
  double azimuth = 0.0, elevation = 0.0;
  Vec3 centre = Vec3::Zero();
  double scale_px_per_m = 1.0;
  Eigen::Vector2d offset_px = Eigen::Vector2d::Zero();
  int width_px = 0, height_px = 0;
  /// Pixel (x right, y down) of a world point.
  Eigen::Vector2d project(const Vec3& world) const;
  /// Larger is nearer the viewer (painter's order).
  double depth(const Vec3& world) const;
};
OverviewLayout overviewLayout(const Map& map, const RenderConfig& config);

/// overview.png: planes coloured by kind, connection lines, the plane graph, and with a
/// trajectory its searched path and the trajectory coloured by speed.
Status renderOverview(const Map& map, const TrajectoryFile* trajectory, const std::string& path, const RenderConfig& config);

/// The speed plot's axes: value -> pixel in panel 0 (v [m/s]) or 1 (ω [rad/s]).
struct SpeedPlotLayout {
  int left_px = 80, right_px = 0;
  int top_px[2] = {0, 0}, bottom_px[2] = {0, 0};
  double t_max = 1.0;
  double lo[2] = {0, 0}, hi[2] = {1, 1};
  Eigen::Vector2d toPx(double t, double value, int panel) const;
};
SpeedPlotLayout speedPlotLayout(const TrajectoryFile& trajectory, const RenderConfig& config);
/// speed.png: v(t) and ω(t) with the limits in force drawn over them and the plane switches marked.
Status renderSpeedPlot(const TrajectoryFile& trajectory, const std::string& path, const RenderConfig& config);

/// Everything for DIR: the plane images, overview.png, planes.ply, esdf.ply, graph.ply and,
/// with a trajectory, speed.png and trajectory.ply.
Status renderAll(const Map& map, const TrajectoryFile* trajectory, const std::string& dir, const RenderConfig& config,
                 std::vector<std::string>* written);

}  // namespace planemap::compiler
