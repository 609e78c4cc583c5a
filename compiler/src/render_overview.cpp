// The 3D overview: a fixed oblique orthographic view of every plane's drivable cells coloured
// by kind (painter's order), the connection lines, the plane graph, and the searched path and
// the trajectory coloured by speed.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "file_output.hpp"
#include "planemap/compiler/render.hpp"

namespace planemap::compiler {
namespace {

cv::Point px(const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))); }
cv::Scalar bgr(const unsigned char c[3]) { return cv::Scalar(c[0], c[1], c[2]); }

}  // namespace

Eigen::Vector2d OverviewLayout::project(const Vec3& w) const {
  const Vec3 p = w - centre;
  const double x1 = std::cos(azimuth) * p.x() - std::sin(azimuth) * p.y();
  const double y1 = std::sin(azimuth) * p.x() + std::cos(azimuth) * p.y();
  const double up = y1 * std::sin(elevation) + p.z() * std::cos(elevation);
  return Eigen::Vector2d(width_px / 2.0 + scale_px_per_m * x1, height_px / 2.0 - scale_px_per_m * up) + offset_px;
}

double OverviewLayout::depth(const Vec3& w) const {
  const Vec3 p = w - centre;
  const double y1 = std::sin(azimuth) * p.x() + std::cos(azimuth) * p.y();
  return -y1 * std::cos(elevation) + p.z() * std::sin(elevation);
}

OverviewLayout overviewLayout(const Map& map, const RenderConfig& config) {
  OverviewLayout L;
  L.azimuth = config.overview_azimuth_rad;
  L.elevation = config.overview_elevation_rad;
  L.width_px = config.overview_width_px;
  L.height_px = config.overview_height_px;
  // Fit the planes' polygons into the picture (with room for the title and the legend).
  Vec3List corners;
  for (const Plane& p : map.planes)
    for (const Vec2& v : p.polygon) corners.push_back(p.world_from_plane * Vec3(v.x(), v.y(), 0.0));
  if (corners.empty()) corners.push_back(Vec3::Zero());
  Vec3 lo = corners.front(), hi = corners.front();
  for (const Vec3& c : corners) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  L.centre = 0.5 * (lo + hi);
  L.scale_px_per_m = 1.0;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (const Vec3& c : corners) {
    const Eigen::Vector2d q = L.project(c);
    umin = std::min(umin, q.x()), umax = std::max(umax, q.x()), vmin = std::min(vmin, q.y()), vmax = std::max(vmax, q.y());
  }
  const double usable_w = L.width_px - 260.0, usable_h = L.height_px - 120.0;
  L.scale_px_per_m = std::min(usable_w / std::max(1e-6, umax - umin), usable_h / std::max(1e-6, vmax - vmin));
  // With this scale the box spans scale * (umax - umin); centre it left of the legend, below the title.
  const double mid_u = 0.5 * (umin + umax) - L.width_px / 2.0, mid_v = 0.5 * (vmin + vmax) - L.height_px / 2.0;
  L.offset_px = Eigen::Vector2d(10.0 + usable_w / 2.0 - L.width_px / 2.0 - L.scale_px_per_m * mid_u,
                                60.0 + usable_h / 2.0 - L.height_px / 2.0 - L.scale_px_per_m * mid_v);
  return L;
}

Status renderOverview(const Map& map, const TrajectoryFile* traj, const std::string& path, const RenderConfig& config) {
  const OverviewLayout L = overviewLayout(map, config);
  cv::Mat img(L.height_px, L.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  // Drivable cells, far to near.
  struct Quad {
    double depth;
    cv::Point pts[4];
    int plane;
  };
  std::vector<Quad> quads;
  for (std::size_t pi = 0; pi < map.planes.size(); ++pi) {
    const Plane& p = map.planes[pi];
    const PlaneGrid& g = p.grid;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        if (!isDrivable(g.state(r, c))) continue;
        Quad q;
        q.plane = static_cast<int>(pi);
        const Vec2 o = g.origin_m + g.resolution_m * Vec2(c, r);
        const Vec2 k[4] = {o, o + Vec2(g.resolution_m, 0), o + Vec2(g.resolution_m, g.resolution_m), o + Vec2(0, g.resolution_m)};
        for (int i = 0; i < 4; ++i) q.pts[i] = px(L.project(p.world_from_plane * Vec3(k[i].x(), k[i].y(), 0.0)));
        const Vec2 m = o + Vec2(0.5, 0.5) * g.resolution_m;
        q.depth = L.depth(p.world_from_plane * Vec3(m.x(), m.y(), 0.0));
        quads.push_back(q);
      }
  }
  std::sort(quads.begin(), quads.end(), [](const Quad& a, const Quad& b) { return a.depth < b.depth; });
  // Shade by height, darker below, so that stacked levels stay apart.
  double zlo = 1e300, zhi = -1e300;
  for (const Plane& p : map.planes) zlo = std::min(zlo, p.world_from_plane.translation().z()), zhi = std::max(zhi, p.world_from_plane.translation().z());
  for (const Quad& q : quads) {
    const Plane& p = map.planes[static_cast<std::size_t>(q.plane)];
    unsigned char c[3];
    kindColour(p.kind, c);
    const double f = zhi > zlo ? (p.world_from_plane.translation().z() - zlo) / (zhi - zlo) : 1.0;
    const double shade = 0.7 + 0.3 * f;
    const cv::Scalar colour(c[0] * shade, c[1] * shade, c[2] * shade);
    cv::fillConvexPoly(img, q.pts, 4, colour, cv::LINE_8);
  }
  // Plane outlines.
  for (const Plane& p : map.planes) {
    std::vector<cv::Point> poly;
    for (const Vec2& v : p.polygon) poly.push_back(px(L.project(p.world_from_plane * Vec3(v.x(), v.y(), 0.0))));
    if (poly.size() >= 2) cv::polylines(img, poly, true, cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
  }
  // Connection lines, then the graph.
  for (const Connection& c : map.connections) {
    cv::line(img, px(L.project(c.endpoint0)), px(L.project(c.endpoint1)), cv::Scalar(0, 0, 0), 5, cv::LINE_AA);
    cv::line(img, px(L.project(c.endpoint0)), px(L.project(c.endpoint1)), cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  }
  for (const GraphEdge& e : map.edges)
    cv::line(img, px(L.project(map.vertices[static_cast<std::size_t>(e.vertex_a)].position)),
             px(L.project(map.vertices[static_cast<std::size_t>(e.vertex_b)].position)), cv::Scalar(40, 40, 230), 1, cv::LINE_AA);
  for (const GraphVertex& v : map.vertices) cv::circle(img, px(L.project(v.position)), 4, cv::Scalar(40, 40, 230), cv::FILLED, cv::LINE_AA);
  double v_max = 0.0;
  if (traj) {
    for (std::size_t i = 1; i < traj->search_path.size(); ++i)
      cv::line(img, px(L.project(traj->search_path[i - 1])), px(L.project(traj->search_path[i])), cv::Scalar(60, 170, 60), 2, cv::LINE_AA);
    for (const TrajectorySample& s : traj->samples) v_max = std::max({v_max, std::abs(s.v), s.v_limit});
    for (std::size_t i = 1; i < traj->samples.size(); ++i) {
      unsigned char c[3];
      speedColour(std::abs(traj->samples[i].v), v_max, c);
      cv::line(img, px(L.project(traj->samples[i - 1].position)), px(L.project(traj->samples[i].position)), bgr(c), 4, cv::LINE_AA);
    }
  }
  // Title and legend.
  cv::putText(img, "planemap overview: planes by kind, connection lines (white), plane graph (red)" +
                       std::string(traj ? ", searched path (green), trajectory by speed" : ""),
              cv::Point(15, 30), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const int lx = L.width_px - 220;
  int ly = 70;
  for (PlaneKind k : {PlaneKind::kFloor, PlaneKind::kRamp, PlaneKind::kStair}) {
    unsigned char c[3];
    kindColour(k, c);
    cv::rectangle(img, cv::Rect(lx, ly, 18, 18), bgr(c), cv::FILLED);
    cv::putText(img, toString(k), cv::Point(lx + 26, ly + 14), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    ly += 26;
  }
  if (traj && v_max > 0.0) {
    ly += 10;
    cv::putText(img, "speed [m/s]", cv::Point(lx, ly + 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    ly += 22;
    for (int i = 0; i < 150; ++i) {
      unsigned char c[3];
      speedColour(v_max * (1.0 - i / 149.0), v_max, c);
      cv::line(img, cv::Point(lx, ly + i), cv::Point(lx + 18, ly + i), bgr(c));
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v_max);
    cv::putText(img, buf, cv::Point(lx + 26, ly + 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, "0", cv::Point(lx + 26, ly + 150), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return writePngAtomically(path, img);
}

}  // namespace planemap::compiler
