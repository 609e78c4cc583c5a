// Stage SetGridmap / SetOverlap / SetOccupied: every plane's state grid in its own frame.
//   Safe       cells with a point of the plane (small holes closed, OpenCV morphology)
//   Occupied   cells under a wall boundary point from obstacle_floor_m, or under at least
//              min_clutter_points loose clutter points from bump_height_m, up to the robot's
//              height
//   Interline  cells on a connection line of the plane (Unknown cells across from the line,
//              between it and the plane's own points, up to line_fill_m, become Safe: a
//              stair's line lies half a tread before its first riser)
//   Overlap    cells past a connection line inside the other plane's boundary
//   Boundary   Overlap cells next to Safe ones (the sides of a ramp or stair, not its line)
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

constexpr int kPadCells = 3;

std::uint8_t u8(CellState s) { return static_cast<std::uint8_t>(s); }

/// The Safe mask closed with radius r cells: a square for one cell, a disc beyond.
cv::Mat closed(const cv::Mat& observed, int r) {
  cv::Mat out;
  if (r <= 0) return observed.clone();
  const int k = 2 * r + 1;
  cv::morphologyEx(observed, out, cv::MORPH_CLOSE,
                   cv::getStructuringElement(r == 1 ? cv::MORPH_RECT : cv::MORPH_ELLIPSE, cv::Size(k, k)));
  return out;
}

/// The closing radius that follows the scan's own gaps, on a sparse scan (fewer than
/// sparse_occupancy of the cells next to an observed cell observed). How much of the plane a closing makes
/// Safe, against its radius, is an S: flat while the radius is below the typical gap between
/// points, steep once it reaches it, flat again once the gaps are filled. If some step of one
/// cell makes more than fill_gain_fraction of the plane Safe (a sparse scan: the gaps are
/// several cells wide), the radius is the first after the steepest step where a step gains
/// less than that; otherwise (a dense scan, a voxel map: the first closing fills the gaps)
/// fill_holes_cells. At most max_fill_m.
int closingRadius(const cv::Mat& observed, const cv::Mat& inside, const GridConfig& config) {
  // Dense: most cells next to an observed cell are observed too; then the first closing is it.
  {
    cv::Mat around;
    cv::dilate(observed, around, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    const int near = cv::countNonZero(around), seen = cv::countNonZero(observed);
    if (near == 0 || seen >= config.sparse_occupancy * near) return config.fill_holes_cells;
  }
  const double hull = std::max(1, cv::countNonZero(inside));
  auto coverage = [&](int r) {
    cv::Mat c;
    cv::bitwise_and(closed(observed, r), inside, c);
    return cv::countNonZero(c);
  };
  const int base = config.fill_holes_cells;
  const int max_r = std::max(base, static_cast<int>(config.max_fill_m / config.resolution_m));
  const double threshold = config.fill_gain_fraction * hull;
  std::vector<int> cover{coverage(base)};
  int steepest = -1;
  double steepest_gain = threshold;
  for (int r = base + 1; r <= max_r; ++r) {
    cover.push_back(coverage(r));
    const double gain = cover.back() - cover[cover.size() - 2];
    if (gain > steepest_gain) steepest_gain = gain, steepest = r;
    if (steepest >= 0 && gain < threshold) return r - 1;  // the curve has flattened again
  }
  return steepest >= 0 ? max_r : base;
}

}  // namespace

Status rasterisePlanes(const std::vector<PlaneGeometry>& planes, const std::vector<Connection>& connections,
                       const ObstaclePoints& obstacles, const GridConfig& config, const RobotConfig& robot,
                       std::vector<PlaneGrid>* out) {
  out->clear();
  const double res = config.resolution_m;
  for (std::size_t pi = 0; pi < planes.size(); ++pi) {
    const PlaneGeometry& P = planes[pi];
    PlaneGrid g;
    g.resolution_m = res;
    Eigen::AlignedBox2d box;
    for (const Vec2& v : P.polygon) box.extend(v);
    g.origin_m = Vec2(std::floor(box.min().x() / res) - kPadCells, std::floor(box.min().y() / res) - kPadCells) * res;
    g.cols = static_cast<int>(std::ceil((box.max().x() - g.origin_m.x()) / res)) + kPadCells;
    g.rows = static_cast<int>(std::ceil((box.max().y() - g.origin_m.y()) / res)) + kPadCells;
    if (static_cast<double>(g.rows) * g.cols > 4.0e7) {
      return Status(StatusCode::kInvalidArgument, "rasterise: plane " + std::to_string(pi) + " needs a grid of " +
                                                      std::to_string(g.rows) + " x " + std::to_string(g.cols) +
                                                      " cells; raise grid.resolution_m");
    }
    g.states.assign(g.size(), u8(CellState::kUnknown));

    // Safe: cells with points, small holes closed, kept inside the boundary.
    cv::Mat safe(g.rows, g.cols, CV_8U, cv::Scalar(0));
    for (const Vec2& p : P.points2d) {
      int r, c;
      if (g.cellOf(p, &r, &c)) safe.at<std::uint8_t>(r, c) = 255;
    }
    const cv::Mat observed = safe.clone();
    cv::Mat inside(g.rows, g.cols, CV_8U, cv::Scalar(0));
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        if (pointInPolygon(P.polygon, g.cellCenter(r, c))) inside.at<std::uint8_t>(r, c) = 255;
      }
    }
    safe = closed(observed, closingRadius(observed, inside, config));
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        if (safe.at<std::uint8_t>(r, c) && inside.at<std::uint8_t>(r, c)) {
          g.states[g.index(r, c)] = u8(CellState::kSafe);
        }
      }
    }
    // Occupied: walls from just below the plane, loose clutter from a bump's height, up to
    // the robot's height.
    const Isometry3 inv = P.world_from_plane.inverse();
    auto mark = [&](const PointList& points, double floor_m, int min_points) {
      std::vector<int> count(g.size(), 0);
      for (const Point3f& o : points) {
        const Vec3 q = inv * o.cast<double>();
        if (q.z() < floor_m || q.z() > robot.height_m) continue;
        int r, c;
        if (!g.cellOf(q.head<2>(), &r, &c)) continue;
        if (++count[g.index(r, c)] >= min_points) g.states[g.index(r, c)] = u8(CellState::kOccupied);
      }
    };
    mark(obstacles.edges, config.obstacle_floor_m, 1);
    mark(obstacles.loose, config.bump_height_m, config.min_clutter_points);
    // A hole the closing filled next to an obstacle is the obstacle's own footprint (the
    // unseen floor under a wall), not floor.
    if (config.fill_holes_cells > 0) {
      std::vector<std::uint8_t> states = g.states;
      for (int r = 0; r < g.rows; ++r) {
        for (int c = 0; c < g.cols; ++c) {
          if (g.states[g.index(r, c)] != u8(CellState::kSafe) || observed.at<std::uint8_t>(r, c)) continue;
          bool near = false;
          for (int dr = -config.fill_holes_cells; dr <= config.fill_holes_cells && !near; ++dr) {
            for (int dc = -config.fill_holes_cells; dc <= config.fill_holes_cells && !near; ++dc) {
              const int rr = r + dr, cc = c + dc;
              near = rr >= 0 && cc >= 0 && rr < g.rows && cc < g.cols && g.states[g.index(rr, cc)] == u8(CellState::kOccupied);
            }
          }
          if (near) states[g.index(r, c)] = u8(CellState::kOccupied);
        }
      }
      g.states.swap(states);
    }
    // A one-cell sliver of Safe between two obstacle cells is the inside of a wall.
    {
      std::vector<std::uint8_t> states = g.states;
      auto occupied = [&](int r, int c) {
        return r >= 0 && c >= 0 && r < g.rows && c < g.cols && g.states[g.index(r, c)] == u8(CellState::kOccupied);
      };
      for (int r = 0; r < g.rows; ++r) {
        for (int c = 0; c < g.cols; ++c) {
          if (g.states[g.index(r, c)] != u8(CellState::kSafe)) continue;
          if ((occupied(r, c - 1) && occupied(r, c + 1)) || (occupied(r - 1, c) && occupied(r + 1, c))) {
            states[g.index(r, c)] = u8(CellState::kOccupied);
          }
        }
      }
      g.states.swap(states);
    }
    // Interline and Overlap, per connection of this plane.
    for (const Connection& con : connections) {
      if (con.plane_a != static_cast<int>(pi) && con.plane_b != static_cast<int>(pi)) continue;
      const PlaneGeometry& other = planes[static_cast<std::size_t>(con.plane_a == static_cast<int>(pi) ? con.plane_b : con.plane_a)];
      const Vec2 a = (inv * con.endpoint0).head<2>(), b = (inv * con.endpoint1).head<2>();
      Vec2List other_poly;
      for (const Vec2& v : other.polygon) {
        other_poly.push_back((inv * (other.world_from_plane * Vec3(v.x(), v.y(), 0.0))).head<2>());
      }
      if (signedArea(other_poly) < 0) std::reverse(other_poly.begin(), other_poly.end());
      const Vec2 dir = (b - a).normalized();
      const Vec2 nrm(-dir.y(), dir.x());
      const double len = (b - a).norm();
      // The other plane lies on the side of the line where its points near the line are and
      // this plane's are not: the mean side of each plane's nearby points, compared.
      auto meanSide = [&](const PlaneGeometry& plane) {
        double sum = 0.0;
        std::size_t n = 0;
        for (const Vec2& v : plane.points2d) {
          const Vec2 q = (inv * (plane.world_from_plane * Vec3(v.x(), v.y(), 0.0))).head<2>();
          const double along = dir.dot(q - a), across = nrm.dot(q - a);
          if (along < 0 || along > len || std::abs(across) > config.overlap_depth_m) continue;
          sum += across > 0 ? 1.0 : -1.0;
          ++n;
        }
        return n ? sum / static_cast<double>(n) : 0.0;
      };
      const double other_side = meanSide(other) - meanSide(P) >= 0 ? 1.0 : -1.0;
      for (int r = 0; r < g.rows; ++r) {
        for (int c = 0; c < g.cols; ++c) {
          std::uint8_t& s = g.states[g.index(r, c)];
          if (s == u8(CellState::kOccupied)) continue;
          const Vec2 x = g.cellCenter(r, c);
          if (distanceToSegment(x, a, b) <= 0.75 * res) {
            s = u8(CellState::kInterline);
            continue;
          }
          if (s == u8(CellState::kInterline)) continue;
          const double side = other_side * nrm.dot(x - a);
          if (side > 0.0 && side <= config.overlap_depth_m && pointInPolygon(other_poly, x)) {
            s = u8(CellState::kOverlap);
          } else if (side <= 0.0 && s == u8(CellState::kUnknown) && -side <= config.line_fill_m && dir.dot(x - a) >= 0.0 &&
                     dir.dot(x - a) <= len && pointInPolygon(P.polygon, x)) {
            s = u8(CellState::kSafe);  // the gap between a line and the plane's first points, across the line only
          }
        }
      }
    }
    // Boundary: Overlap cells 4-adjacent to Safe cells.
    std::vector<std::uint8_t> states = g.states;
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        if (g.states[g.index(r, c)] != u8(CellState::kOverlap)) continue;
        const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
        for (int k = 0; k < 4; ++k) {
          const int rr = r + dr[k], cc = c + dc[k];
          if (rr >= 0 && cc >= 0 && rr < g.rows && cc < g.cols && g.states[g.index(rr, cc)] == u8(CellState::kSafe)) {
            states[g.index(r, c)] = u8(CellState::kBoundary);
            break;
          }
        }
      }
    }
    g.states.swap(states);
    out->push_back(std::move(g));
  }
  return Status::Ok();
}

}  // namespace planemap::compiler
