// Plane pictures with OpenCV: state grids and ESDFs, titled, with legends and scale bars.
#include "planemap/compiler/render.hpp"

#include "file_output.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace planemap::compiler {
namespace {

const char* kStateNames[kNumCellStates] = {"Unknown", "Safe", "Interline", "Overlap", "Boundary", "Occupied"};

void title(cv::Mat& img, const Plane& p, const std::string& what) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "plane %d  %s  %.1f deg  %s", p.id, toString(p.kind), p.inclination_rad * 180.0 / M_PI,
                what.c_str());
  cv::putText(img, buf, cv::Point(10, 25), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

/// A scale bar of a round length in metres, bottom left.
void scaleBar(cv::Mat& img, const PlaneGrid& g, const GridImageLayout& L) {
  const double px_per_m = L.scale_px / g.resolution_m;
  double len = 1.0;
  for (double c : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
    if (c * px_per_m <= 0.3 * (L.width_px - 2 * L.margin_px)) len = c;
  }
  const int x0 = L.margin_px, y = L.height_px - 15, x1 = x0 + static_cast<int>(std::lround(len * px_per_m));
  cv::line(img, cv::Point(x0, y), cv::Point(x1, y), cv::Scalar(0, 0, 0), 3);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g m", len);
  cv::putText(img, buf, cv::Point(x1 + 8, y + 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

cv::Mat canvas(const GridImageLayout& L) { return cv::Mat(L.height_px, L.width_px, CV_8UC3, cv::Scalar(255, 255, 255)); }

void fillCell(cv::Mat& img, const PlaneGrid& g, const GridImageLayout& L, int r, int c, const cv::Vec3b& colour) {
  const int x = L.margin_px + c * L.scale_px, y = L.top_px + (g.rows - 1 - r) * L.scale_px;
  cv::rectangle(img, cv::Rect(x, y, L.scale_px, L.scale_px), cv::Scalar(colour[0], colour[1], colour[2]), cv::FILLED);
}

}  // namespace

void GridImageLayout::cellCenterPx(const PlaneGrid& grid, int row, int col, int* x, int* y) const {
  *x = margin_px + col * scale_px + scale_px / 2;
  *y = top_px + (grid.rows - 1 - row) * scale_px + scale_px / 2;
}

GridImageLayout gridImageLayout(const PlaneGrid& grid, const RenderConfig& config) {
  GridImageLayout L;
  L.scale_px = std::max(1, config.max_image_px / std::max(1, std::max(grid.rows, grid.cols)));
  L.width_px = 2 * L.margin_px + grid.cols * L.scale_px + 170;  // room for the legend
  L.height_px = L.top_px + grid.rows * L.scale_px + 40;
  L.height_px = std::max(L.height_px, L.top_px + 200);
  return L;
}

void stateColour(CellState s, unsigned char bgr[3]) {
  static const unsigned char k[kNumCellStates][3] = {
      {90, 90, 90}, {110, 200, 90}, {255, 255, 255}, {230, 170, 60}, {0, 150, 255}, {30, 30, 220}};
  const int i = std::clamp(static_cast<int>(s), 0, kNumCellStates - 1);
  std::copy(k[i], k[i] + 3, bgr);
}

namespace {
/// OpenCV's colour map `map` as 256 BGR entries.
const cv::Mat& colourTable(int map) {
  static const cv::Mat viridis = [] {
    cv::Mat ramp(1, 256, CV_8U), out;
    for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
    cv::applyColorMap(ramp, out, cv::COLORMAP_VIRIDIS);
    return out;
  }();
  static const cv::Mat turbo = [] {
    cv::Mat ramp(1, 256, CV_8U), out;
    for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
    cv::applyColorMap(ramp, out, cv::COLORMAP_TURBO);
    return out;
  }();
  return map == cv::COLORMAP_TURBO ? turbo : viridis;
}
}  // namespace

CellMesh drivableMesh(const Plane& p) {
  const PlaneGrid& g = p.grid;
  CellMesh mesh;
  std::vector<int> corner(static_cast<std::size_t>((g.rows + 1) * (g.cols + 1)), -1);
  auto cornerIndex = [&](int r, int c) {
    int& id = corner[static_cast<std::size_t>(r * (g.cols + 1) + c)];
    if (id < 0) {
      const Vec2 xy = g.origin_m + g.resolution_m * Vec2(c, r);
      id = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(p.world_from_plane * Vec3(xy.x(), xy.y(), 0.0));
    }
    return id;
  };
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      if (!isDrivable(g.state(r, c))) continue;
      const int c00 = cornerIndex(r, c), c01 = cornerIndex(r, c + 1), c11 = cornerIndex(r + 1, c + 1), c10 = cornerIndex(r + 1, c);
      mesh.triangles.insert(mesh.triangles.end(), {c00, c01, c11, c00, c11, c10});
    }
  return mesh;
}

void esdfColour(double d, double d_max, unsigned char bgr[3]) {
  if (!(d > 0.0)) {
    bgr[0] = bgr[1] = bgr[2] = 40;
    return;
  }
  const int i = static_cast<int>(std::lround(255.0 * std::min(1.0, d / d_max)));
  const cv::Vec3b c = colourTable(cv::COLORMAP_VIRIDIS).at<cv::Vec3b>(0, i);
  std::copy(&c[0], &c[0] + 3, bgr);
}

void speedColour(double v, double v_max, unsigned char bgr[3]) {
  const double f = v_max > 0 ? std::clamp(v / v_max, 0.0, 1.0) : 0.0;
  const cv::Vec3b c = colourTable(cv::COLORMAP_TURBO).at<cv::Vec3b>(0, static_cast<int>(std::lround(255.0 * f)));
  std::copy(&c[0], &c[0] + 3, bgr);
}

void kindColour(PlaneKind kind, unsigned char bgr[3]) {
  static const unsigned char k[3][3] = {{200, 170, 120}, {90, 190, 250}, {200, 120, 230}};  // floor, ramp, stair
  const int i = std::clamp(static_cast<int>(kind), 0, 2);
  std::copy(k[i], k[i] + 3, bgr);
}

Status renderPlaneImages(const Map& map, const std::string& dir, const RenderConfig& config,
                         std::vector<std::string>* written) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return Status(StatusCode::kIoError, "output folder '" + dir + "' does not exist");
  for (const Plane& p : map.planes) {
    const PlaneGrid& g = p.grid;
    const GridImageLayout L = gridImageLayout(g, config);
    const int legend_x = L.margin_px + g.cols * L.scale_px + 15;
    // States.
    cv::Mat states = canvas(L);
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        unsigned char bgr[3];
        stateColour(g.state(r, c), bgr);
        fillCell(states, g, L, r, c, cv::Vec3b(bgr[0], bgr[1], bgr[2]));
      }
    }
    for (int s = 0; s < kNumCellStates; ++s) {
      unsigned char bgr[3];
      stateColour(static_cast<CellState>(s), bgr);
      const int y = L.top_px + 22 * s;
      cv::rectangle(states, cv::Rect(legend_x, y, 16, 16), cv::Scalar(bgr[0], bgr[1], bgr[2]), cv::FILLED);
      cv::rectangle(states, cv::Rect(legend_x, y, 16, 16), cv::Scalar(0, 0, 0), 1);
      cv::putText(states, kStateNames[s], cv::Point(legend_x + 22, y + 13), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    title(states, p, "cell states");
    scaleBar(states, g, L);
    // ESDF: obstacles (d <= 0) dark, free space coloured by distance.
    cv::Mat esdf = canvas(L);
    auto colourOf = [&](double d) {
      unsigned char bgr[3];
      esdfColour(d, config.esdf_max_m, bgr);
      return cv::Vec3b(bgr[0], bgr[1], bgr[2]);
    };
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) fillCell(esdf, g, L, r, c, colourOf(g.esdf_m[g.index(r, c)]));
    }
    for (int i = 0; i < 120; ++i) {  // the colour bar
      const double d = config.esdf_max_m * (1.0 - i / 119.0);
      const cv::Vec3b col = colourOf(std::max(d, 1e-3));
      cv::line(esdf, cv::Point(legend_x, L.top_px + i), cv::Point(legend_x + 16, L.top_px + i), cv::Scalar(col[0], col[1], col[2]));
    }
    char buf[48];
    std::snprintf(buf, sizeof(buf), ">= %.1f m", config.esdf_max_m);
    cv::putText(esdf, buf, cv::Point(legend_x + 22, L.top_px + 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(esdf, "0 m", cv::Point(legend_x + 22, L.top_px + 120), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::rectangle(esdf, cv::Rect(legend_x, L.top_px + 130, 16, 16), cv::Scalar(40, 40, 40), cv::FILLED);
    cv::putText(esdf, "obstacle", cv::Point(legend_x + 22, L.top_px + 143), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    title(esdf, p, "ESDF");
    scaleBar(esdf, g, L);
    char name[64];
    for (const auto& [img, what] : {std::make_pair(&states, "states"), std::make_pair(&esdf, "esdf")}) {
      std::snprintf(name, sizeof(name), "plane_%02d_%s.png", p.id, what);
      const std::string path = (std::filesystem::path(dir) / name).string();
      const Status s = writePngAtomically(path, *img);
      if (!s.ok()) return s;
      written->push_back(path);
    }
  }
  return Status::Ok();
}

}  // namespace planemap::compiler
