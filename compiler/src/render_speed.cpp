// The speed plot: v(t) over the slope speed limit in force, ω(t) within the turn-rate limit the
// v-ω coupling leaves, plane switches as vertical lines (the paper's Fig. 6).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "file_output.hpp"
#include "planemap/compiler/ply_export.hpp"
#include "planemap/compiler/render.hpp"

namespace planemap::compiler {
namespace {

cv::Point px(const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))); }

double niceStep(double range) {
  const double raw = range / 5.0, mag = std::pow(10.0, std::floor(std::log10(std::max(raw, 1e-9))));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10.0 * mag;
}

void dashed(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& c) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int n = std::max(1, static_cast<int>(len / 8.0));
  for (int i = 0; i < n; i += 2) {
    const cv::Point p(a.x + (b.x - a.x) * i / n, a.y + (b.y - a.y) * i / n);
    const cv::Point q(a.x + (b.x - a.x) * (i + 1) / n, a.y + (b.y - a.y) * (i + 1) / n);
    cv::line(img, p, q, c, 2, cv::LINE_AA);
  }
}

}  // namespace

Eigen::Vector2d SpeedPlotLayout::toPx(double t, double value, int panel) const {
  const double x = left_px + (right_px - left_px) * (t / std::max(1e-9, t_max));
  const double f = (value - lo[panel]) / std::max(1e-9, hi[panel] - lo[panel]);
  return Eigen::Vector2d(x, bottom_px[panel] - f * (bottom_px[panel] - top_px[panel]));
}

SpeedPlotLayout speedPlotLayout(const TrajectoryFile& t, const RenderConfig& config) {
  SpeedPlotLayout L;
  L.right_px = config.plot_width_px - 30;
  const int h = config.plot_height_px;
  L.top_px[0] = 60, L.bottom_px[0] = h / 2 - 30;
  L.top_px[1] = h / 2 + 30, L.bottom_px[1] = h - 50;
  L.t_max = std::max(1e-3, t.samples.back().t);
  double vmax = 0.1, vmin = 0.0, wmax = 0.1;
  for (const TrajectorySample& s : t.samples) {
    vmax = std::max({vmax, s.v, s.v_limit});
    vmin = std::min(vmin, s.v);
    wmax = std::max({wmax, std::abs(s.omega), s.omega_limit});
  }
  L.lo[0] = vmin * 1.1, L.hi[0] = vmax * 1.1;
  L.lo[1] = -wmax * 1.1, L.hi[1] = wmax * 1.1;
  return L;
}

Status renderSpeedPlot(const TrajectoryFile& t, const std::string& path, const RenderConfig& config) {
  const SpeedPlotLayout L = speedPlotLayout(t, config);
  cv::Mat img(config.plot_height_px, config.plot_width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const char* names[2] = {"v [m/s]", "omega [rad/s]"};
  const cv::Scalar curve(200, 90, 20), limit(40, 40, 220), axis(0, 0, 0), grid(225, 225, 225);
  for (int panel = 0; panel < 2; ++panel) {
    // Grid, ticks and labels.
    const double step = niceStep(L.hi[panel] - L.lo[panel]);
    for (double v = std::ceil(L.lo[panel] / step) * step; v <= L.hi[panel] + 1e-9; v += step) {
      const cv::Point a = px(L.toPx(0, v, panel)), b = px(L.toPx(L.t_max, v, panel));
      cv::line(img, a, b, grid, 1);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2g", std::abs(v) < 1e-12 ? 0.0 : v);
      cv::putText(img, buf, cv::Point(10, a.y + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
    }
    const double tstep = niceStep(L.t_max);
    for (double s = 0; s <= L.t_max + 1e-9; s += tstep) {
      const cv::Point a = px(L.toPx(s, L.lo[panel], panel));
      cv::line(img, a, cv::Point(a.x, a.y + 5), axis, 1);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", s);
      cv::putText(img, buf, cv::Point(a.x - 8, a.y + 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
    }
    cv::rectangle(img, px(L.toPx(0, L.hi[panel], panel)), px(L.toPx(L.t_max, L.lo[panel], panel)), axis, 1);
    cv::putText(img, names[panel], cv::Point(L.left_px, L.top_px[panel] - 10), cv::FONT_HERSHEY_SIMPLEX, 0.55, axis, 1, cv::LINE_AA);
  }
  // Plane switches.
  int switches = 0;
  for (std::size_t i = 1; i < t.samples.size(); ++i) {
    if (t.samples[i].plane == t.samples[i - 1].plane) continue;
    for (int panel = 0; panel < 2; ++panel) {
      const cv::Point a = px(L.toPx(t.samples[i].t, L.lo[panel], panel)), b = px(L.toPx(t.samples[i].t, L.hi[panel], panel));
      cv::line(img, a, b, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "plane %d", t.samples[i].plane);
    const cv::Point at = px(L.toPx(t.samples[i].t, L.hi[0], 0));
    cv::putText(img, buf, cv::Point(at.x + 3, at.y + 14 + 14 * (switches++ % 2)), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(110, 110, 110), 1, cv::LINE_AA);
  }
  // Limits (dashed) and curves.
  const bool limits = t.samples.front().v_limit >= 0.0;
  for (std::size_t i = 1; i < t.samples.size(); ++i) {
    const TrajectorySample &a = t.samples[i - 1], &b = t.samples[i];
    if (limits && i % 2 == 1) {
      dashed(img, px(L.toPx(a.t, a.v_limit, 0)), px(L.toPx(b.t, b.v_limit, 0)), limit);
      dashed(img, px(L.toPx(a.t, a.omega_limit, 1)), px(L.toPx(b.t, b.omega_limit, 1)), limit);
      dashed(img, px(L.toPx(a.t, -a.omega_limit, 1)), px(L.toPx(b.t, -b.omega_limit, 1)), limit);
    }
    cv::line(img, px(L.toPx(a.t, a.v, 0)), px(L.toPx(b.t, b.v, 0)), curve, 2, cv::LINE_AA);
    cv::line(img, px(L.toPx(a.t, a.omega, 1)), px(L.toPx(b.t, b.omega, 1)), curve, 2, cv::LINE_AA);
  }
  cv::putText(img, "speed profile: v and omega (blue), the limits in force (red, dashed), plane switches (grey); t [s]",
              cv::Point(15, 25), cv::FONT_HERSHEY_SIMPLEX, 0.55, axis, 1, cv::LINE_AA);
  if (!limits)
    cv::putText(img, "(the trajectory file has no v_limit / omega_limit columns)", cv::Point(15, 45), cv::FONT_HERSHEY_SIMPLEX,
                0.45, axis, 1, cv::LINE_AA);
  return writePngAtomically(path, img);
}

Status renderAll(const Map& map, const TrajectoryFile* traj, const std::string& dir, const RenderConfig& config,
                 std::vector<std::string>* written) {
  Status s = renderPlaneImages(map, dir, config, written);
  if (!s.ok()) return s;
  const auto in = [&](const char* name) { return (std::filesystem::path(dir) / name).string(); };
  auto add = [&](const Status& st, const char* name) {
    if (st.ok()) written->push_back(in(name));
    return st;
  };
  if (!(s = add(renderOverview(map, traj, in("overview.png"), config), "overview.png")).ok()) return s;
  if (!(s = add(writePlanesPly(map, in("planes.ply")), "planes.ply")).ok()) return s;
  if (!(s = add(writeEsdfPly(map, in("esdf.ply"), config.esdf_max_m), "esdf.ply")).ok()) return s;
  if (!(s = add(writeGraphPly(map, in("graph.ply")), "graph.ply")).ok()) return s;
  if (traj) {
    double v_max = 0.0;
    for (const TrajectorySample& x : traj->samples) v_max = std::max({v_max, std::abs(x.v), x.v_limit});
    if (!(s = add(renderSpeedPlot(*traj, in("speed.png"), config), "speed.png")).ok()) return s;
    if (!(s = add(writeTrajectoryPly(*traj, in("trajectory.ply"), v_max), "trajectory.ply")).ok()) return s;
  }
  return Status::Ok();
}

}  // namespace planemap::compiler
