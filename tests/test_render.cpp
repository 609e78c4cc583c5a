// Plane pictures are correct, not decorative: a known grid's cells are drawn in their
// state's colour at the right place, and a bad output folder is refused.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "planemap/compiler/ply_export.hpp"
#include "planemap/compiler/render.hpp"
#include "test_support.hpp"

namespace planemap::compiler {
namespace {

TEST(Render, CellsAreDrawnInTheirStateColourAtTheirPlace) {
  Map map = testing::makeTestMap();
  PlaneGrid& g = map.planes[0].grid;
  std::fill(g.states.begin(), g.states.end(), static_cast<std::uint8_t>(CellState::kSafe));
  g.states[g.index(3, 30)] = static_cast<std::uint8_t>(CellState::kOccupied);
  g.states[g.index(15, 2)] = static_cast<std::uint8_t>(CellState::kInterline);
  const std::string dir = testing::scratchDir("render");
  std::vector<std::string> written;
  ASSERT_TRUE(renderPlaneImages(map, dir, RenderConfig{}, &written).ok());
  ASSERT_EQ(written.size(), 4u);
  const cv::Mat img = cv::imread(dir + "/plane_00_states.png");
  ASSERT_FALSE(img.empty());
  const GridImageLayout L = gridImageLayout(g, RenderConfig{});
  ASSERT_EQ(img.cols, L.width_px);
  ASSERT_EQ(img.rows, L.height_px);
  auto expectColour = [&](int r, int c, CellState s) {
    int x, y;
    L.cellCenterPx(g, r, c, &x, &y);
    unsigned char bgr[3];
    stateColour(s, bgr);
    const cv::Vec3b px = img.at<cv::Vec3b>(y, x);
    EXPECT_EQ(px, cv::Vec3b(bgr[0], bgr[1], bgr[2])) << "cell " << r << "," << c;
  };
  expectColour(3, 30, CellState::kOccupied);
  expectColour(15, 2, CellState::kInterline);
  expectColour(4, 30, CellState::kSafe);
  expectColour(0, 0, CellState::kSafe);
  // Row 0 is drawn at the bottom: plane +y points up in the picture.
  int x0, y0, x1, y1;
  L.cellCenterPx(g, 0, 0, &x0, &y0);
  L.cellCenterPx(g, g.rows - 1, 0, &x1, &y1);
  EXPECT_GT(y0, y1);
}

TEST(Render, RefusesAMissingFolder) {
  std::vector<std::string> written;
  const Status s = renderPlaneImages(testing::makeTestMap(), "/nonexistent/folder", RenderConfig{}, &written);
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_TRUE(written.empty());
}

/// One level floor, all Safe but one Occupied block, and a straight trajectory across it.
Map floorMap() {
  Map map = testing::makeTestMap();
  map.planes.resize(1);
  map.connections.clear();
  map.vertices.clear();
  map.edges.clear();
  PlaneGrid& g = map.planes[0].grid;
  std::fill(g.states.begin(), g.states.end(), static_cast<std::uint8_t>(CellState::kSafe));
  for (int r = 14; r < 18; ++r)
    for (int c = 30; c < 36; ++c) g.states[g.index(r, c)] = static_cast<std::uint8_t>(CellState::kOccupied);
  return map;
}

TrajectoryFile straightTrajectory() {
  TrajectoryFile t;
  for (int i = 0; i <= 100; ++i) {
    TrajectorySample s;
    s.t = 0.1 * i;
    s.plane = 0;
    s.position = Vec3(-1.5 + 0.03 * i, 0.4, 0.0);  // world: the floor's frame is offset by y = 1
    s.v = 0.5;
    s.v_limit = 1.0;
    s.omega = 0.2;
    s.omega_limit = 0.5;
    t.samples.push_back(s);
  }
  return t;
}

TEST(Render, OverviewDrawsPlanesByKindAndTheTrajectoryBySpeedWhereTheyAre) {
  const Map map = floorMap();
  const TrajectoryFile t = straightTrajectory();
  const std::string path = testing::scratchDir("overview") + "/overview.png";
  ASSERT_TRUE(renderOverview(map, &t, path, RenderConfig{}).ok());
  const cv::Mat img = cv::imread(path);
  ASSERT_FALSE(img.empty());
  const OverviewLayout L = overviewLayout(map, RenderConfig{});
  auto at = [&](const Vec3& w) {
    const Eigen::Vector2d p = L.project(w);
    return img.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x())));
  };
  const Plane& floor = map.planes[0];
  unsigned char kind[3], speed[3];
  kindColour(PlaneKind::kFloor, kind);
  speedColour(0.5, 1.0, speed);
  // A Safe cell far from the trajectory: the floor colour (a single level is not shaded).
  const Vec2 safe = floor.grid.cellCenter(3, 5);
  EXPECT_EQ(at(floor.world_from_plane * Vec3(safe.x(), safe.y(), 0)), cv::Vec3b(kind[0], kind[1], kind[2]));
  // The Occupied block is not drawn: background.
  const Vec2 blocked = floor.grid.cellCenter(16, 33);
  EXPECT_EQ(at(floor.world_from_plane * Vec3(blocked.x(), blocked.y(), 0)), cv::Vec3b(255, 255, 255));
  // Half way along the trajectory: its speed colour.
  EXPECT_EQ(at(t.samples[50].position), cv::Vec3b(speed[0], speed[1], speed[2]));
}

TEST(Render, SpeedPlotDrawsTheCurveAndTheLimitWhereTheyBelong) {
  const TrajectoryFile t = straightTrajectory();
  const std::string path = testing::scratchDir("speed") + "/speed.png";
  ASSERT_TRUE(renderSpeedPlot(t, path, RenderConfig{}).ok());
  const cv::Mat img = cv::imread(path);
  ASSERT_FALSE(img.empty());
  const SpeedPlotLayout L = speedPlotLayout(t, RenderConfig{});
  auto near = [&](double time, double value, int panel, cv::Vec3b want, int radius) {
    const Eigen::Vector2d p = L.toPx(time, value, panel);
    for (int dx = -radius; dx <= radius; ++dx)
      if (img.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x())) + dx) == want) return true;
    return false;
  };
  const cv::Vec3b curve(200, 90, 20), limit(40, 40, 220);
  EXPECT_TRUE(near(5.0, 0.5, 0, curve, 0));  // v = 0.5
  EXPECT_TRUE(near(5.0, 0.2, 1, curve, 0));  // omega = 0.2
  EXPECT_TRUE(near(5.0, 1.0, 0, limit, 8));  // the speed limit (dashed)
  EXPECT_TRUE(near(5.0, -0.5, 1, limit, 8));  // the lower turn-rate limit
  EXPECT_FALSE(near(5.0, 0.8, 0, curve, 3));  // nothing drawn where v is not
}

/// Header of a PLY file: element name -> count, and the byte size of the header.
std::map<std::string, std::size_t> plyElements(const std::string& path, std::size_t* header_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::map<std::string, std::size_t> out;
  std::string line;
  *header_bytes = 0;
  while (std::getline(in, line)) {
    *header_bytes += line.size() + 1;
    std::istringstream ss(line);
    std::string word, name;
    std::size_t n = 0;
    ss >> word;
    if (word == "element" && (ss >> name >> n)) out[name] = n;
    if (word == "end_header") break;
  }
  return out;
}

TEST(PlyExport, CountsAndSizesMatchTheMap) {
  const Map map = testing::makeTestMap();
  const std::string dir = testing::scratchDir("ply");
  std::size_t drivable = 0, cells = 0;
  for (const Plane& p : map.planes) {
    cells += p.grid.size();
    for (std::uint8_t s : p.grid.states) drivable += s == 1 || s == 2;
  }
  std::size_t header = 0;
  ASSERT_TRUE(writePlanesPly(map, dir + "/planes.ply").ok());
  auto e = plyElements(dir + "/planes.ply", &header);
  EXPECT_EQ(e["face"], 2 * drivable);
  EXPECT_GT(e["vertex"], 0u);
  EXPECT_LE(e["vertex"], 4 * drivable);
  EXPECT_EQ(std::filesystem::file_size(dir + "/planes.ply"), header + e["vertex"] * 15 + e["face"] * 17);
  ASSERT_TRUE(writeEsdfPly(map, dir + "/esdf.ply", 2.0).ok());
  e = plyElements(dir + "/esdf.ply", &header);
  EXPECT_EQ(e["vertex"], cells);
  EXPECT_EQ(std::filesystem::file_size(dir + "/esdf.ply"), header + cells * 23);
  ASSERT_TRUE(writeGraphPly(map, dir + "/graph.ply").ok());
  e = plyElements(dir + "/graph.ply", &header);
  EXPECT_EQ(e["vertex"], map.vertices.size());
  EXPECT_EQ(e["edge"], map.edges.size());
  const TrajectoryFile t = straightTrajectory();
  ASSERT_TRUE(writeTrajectoryPly(t, dir + "/trajectory.ply", 1.0).ok());
  e = plyElements(dir + "/trajectory.ply", &header);
  EXPECT_EQ(e["vertex"], t.samples.size());
  EXPECT_EQ(e["edge"], t.samples.size() - 1);
}

TEST(TrajectoryFileRead, RefusesBadFilesNamingTheCause) {
  const Map map = testing::makeTestMap();
  const std::string dir = testing::scratchDir("trajfile");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string head = "t,plane,x,y,z,yaw,pitch,roll,v,omega\n";
  TrajectoryFile t;
  EXPECT_TRUE(readTrajectoryFile(write("good.csv", head + "0,0,0,0,0,0,0,0,0,0\n0.1,1,0,0,0,0,0,0,0.1,0\n"), map, &t).ok());
  EXPECT_EQ(t.samples.size(), 2u);
  struct Bad {
    const char* name;
    std::string text;
    const char* says;
  };
  const Bad bad[] = {
      {"nocol.csv", "t,plane,x,y,z\n0,0,0,0,0\n1,0,0,0,0\n", "no column 'yaw'"},
      {"word.csv", head + "0,0,0,0,0,0,0,0,0,0\n0.1,0,zero,0,0,0,0,0,0,0\n", "line 3"},
      {"nan.csv", head + "0,0,0,0,0,0,0,0,0,0\n0.1,0,nan,0,0,0,0,0,0,0\n", "non-finite"},
      {"back.csv", head + "1,0,0,0,0,0,0,0,0,0\n0.5,0,0,0,0,0,0,0,0,0\n", "backwards"},
      {"plane.csv", head + "0,0,0,0,0,0,0,0,0,0\n0.1,7,0,0,0,0,0,0,0,0\n", "plane 7"},
      {"short.csv", head + "0,0,0,0,0,0,0,0,0,0\n", "fewer than two"},
      {"bad.json", "{\"samples\": [1, 2", "not valid JSON"},
  };
  for (const Bad& b : bad) {
    const Status s = readTrajectoryFile(write(b.name, b.text), map, &t);
    EXPECT_FALSE(s.ok()) << b.name;
    EXPECT_NE(s.message().find(b.says), std::string::npos) << b.name << ": " << s.message();
    EXPECT_NE(s.message().find(b.name), std::string::npos) << b.name << ": " << s.message();
  }
  EXPECT_EQ(readTrajectoryFile(dir + "/none.csv", map, &t).code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace planemap::compiler
