// Plane pictures are correct, not decorative: a known grid's cells are drawn in their
// state's colour at the right place, and a bad output folder is refused.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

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

}  // namespace
}  // namespace planemap::compiler
