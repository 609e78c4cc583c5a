// validateMap: the rules of schemas/pmap_v1.md, each broken once on the test map, and one of
// them through a file (the loader runs the same rules).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "planemap/common/geometry.hpp"
#include "planemap/common/map_io.hpp"
#include "test_support.hpp"

namespace planemap {
namespace {

using testing::makeTestMap;

bool has(const Status& s, const std::string& text) { return s.message().find(text) != std::string::npos; }

TEST(MapValidate, TheTestMapIsValid) {
  const Status s = validateMap(makeTestMap());
  EXPECT_TRUE(s.ok()) << s.toString();
}

TEST(MapValidate, RefusesPolygonsThatBreakTheSpec) {
  struct Case {
    const char* what;
    Vec2List polygon;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"two vertices", {Vec2(0, 0), Vec2(1, 0)}, "fewer than 3 vertices"},
      {"clockwise", {Vec2(-2, -1), Vec2(-2, 1), Vec2(2, 1), Vec2(2, -1)}, "is clockwise"},
      {"collinear", {Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}, "is degenerate"},
      {"repeated vertex", {Vec2(0, 0), Vec2(1, 0), Vec2(1, 0), Vec2(1, 1)}, "are the same vertex"},
      {"non-convex", {Vec2(0, 0), Vec2(2, 0), Vec2(1, 0.5), Vec2(2, 2), Vec2(0, 2)}, "is not convex"},
      // A pentagram: every turn to the left, but around twice (it crosses itself).
      {"self-crossing",
       {Vec2(std::cos(0.0), std::sin(0.0)), Vec2(std::cos(4 * M_PI / 5), std::sin(4 * M_PI / 5)),
        Vec2(std::cos(8 * M_PI / 5), std::sin(8 * M_PI / 5)), Vec2(std::cos(12 * M_PI / 5), std::sin(12 * M_PI / 5)),
        Vec2(std::cos(16 * M_PI / 5), std::sin(16 * M_PI / 5))},
       "is not simple"},
      {"non-finite", {Vec2(0, 0), Vec2(1, 0), Vec2(NAN, 1)}, "non-finite vertex"},
      {"far away", {Vec2(0, 0), Vec2(1e300, 0), Vec2(0, 1)}, "lies beyond"},
  };
  for (const Case& c : cases) {
    Map map = makeTestMap();
    map.planes[1].polygon = c.polygon;
    const Status s = validateMap(map);
    EXPECT_FALSE(s.ok()) << c.what;
    EXPECT_TRUE(has(s, "/planes/000001/polygon")) << c.what << ": " << s.message();
    EXPECT_TRUE(has(s, c.message)) << c.what << ": " << s.message();
  }
  // Collinear vertices along an edge of a convex polygon are fine (a mitre of 180 degrees).
  Map map = makeTestMap();
  map.planes[1].polygon = {Vec2(-2, -1), Vec2(0, -1), Vec2(2, -1), Vec2(2, 1), Vec2(-2, 1)};
  EXPECT_TRUE(validateMap(map).ok());
}

TEST(MapValidate, RefusesVerticesOffTheirConnectionLine) {
  Map map = makeTestMap();
  map.vertices[1].position += Vec3(50.0, 0.0, 0.0);  // issue 16: 271 s of planning, then a failure
  Status s = validateMap(map);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/graph/vertex_positions row 1 lies 50 m off its connection line 0")) << s.message();
  map = makeTestMap();
  map.vertices[1].position += Vec3(0.0, 0.0, 5e-4);  // within the 1 mm tolerance
  EXPECT_TRUE(validateMap(map).ok());
  map.vertices[1].position = Vec3(2.5, 3.0, 0.0);  // on the line, past its end
  EXPECT_EQ(validateMap(map).code(), StatusCode::kOutOfRange);
}

TEST(MapValidate, RefusesAnInclinationThatDisagreesWithTheNormal) {
  Map map = makeTestMap();
  ASSERT_GT(map.planes[1].inclination_rad, 0.1);
  map.planes[1].inclination_rad = 0.0;  // issue 16: a 30 degree stair set to 0 planned faster
  Status s = validateMap(map);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000001:inclination_rad is 0 but the plane's normal is 0.197")) << s.message();
  // Measured from up, not from world z: a tilted up makes the floor inclined.
  map = makeTestMap();
  map.meta.up = Vec3(0.0, std::sin(0.1), std::cos(0.1));
  s = validateMap(map);
  EXPECT_TRUE(has(s, "/planes/000000:inclination_rad")) << s.message();
  map.planes[0].inclination_rad = 0.1;
  map.planes[1].inclination_rad = std::acos(std::abs(map.planes[1].normal().dot(map.meta.up)));
  EXPECT_TRUE(validateMap(map).ok()) << validateMap(map).toString();
}

TEST(MapValidate, RefusesValuesOutOfRange) {
  Map map = makeTestMap();
  map.planes[0].grid.esdf_m[5] = 1e30f;
  Status s = validateMap(map);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf cell 5 is 1e+30 m, beyond the grid's diagonal")) << s.message();
  map = makeTestMap();
  map.planes[0].grid.resolution_m = 1e-9;
  EXPECT_TRUE(has(validateMap(map), "/planes/000000:resolution_m is 1e-09, outside")) << validateMap(map).message();
  map = makeTestMap();
  map.planes[0].grid.origin_m = Vec2(-1e12, 0.0);
  EXPECT_TRUE(has(validateMap(map), "/planes/000000/grid_origin lies beyond")) << validateMap(map).message();
  map = makeTestMap();
  map.connections[0].endpoint1 = Vec3(2.5, 1e300, 0.0);
  EXPECT_TRUE(has(validateMap(map), "/connections/endpoints row 0 lies beyond")) << validateMap(map).message();
  map = makeTestMap();
  map.planes[1].world_from_plane.translation() = Vec3(1e8, 0.0, 0.0);
  EXPECT_TRUE(has(validateMap(map), "/planes/000001/world_from_plane: origin lies beyond")) << validateMap(map).message();
  map = makeTestMap();
  map.planes[0].grid.rows = 5000;  // the limit is checked before the (now wrong) sizes
  map.planes[0].grid.cols = 10000;
  EXPECT_TRUE(has(validateMap(map), "rows x cols = 50000000 cells, above the limit of 40000000")) << validateMap(map).message();
}

// The writer runs the same rules: an invalid map never reaches a file.
TEST(MapValidate, WriterRefusesWhatTheLoaderWouldRefuse) {
  const std::string dir = testing::scratchDir("map_validate_writer");
  Map map = makeTestMap();
  std::reverse(map.planes[0].polygon.begin(), map.planes[0].polygon.end());
  const Status s = writeMap(map, dir + "/m.pmap");
  EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/polygon is clockwise")) << s.message();
}

}  // namespace
}  // namespace planemap
