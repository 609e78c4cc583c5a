// planemapc diff's comparison against changes made on purpose to a compiled scene: the same
// map gives no change; a removed plane, a connection whose outcome changed and a flight cut
// out of the graph are reported as such, the last as storeys that no longer reach each other.
#include <gtest/gtest.h>

#include <set>

#include "compiled_scene.hpp"
#include "planemap/common/map_diff.hpp"
#include "planemap/common/map_explain.hpp"

namespace planemap {
namespace {

const Map& building() { return testing::compiledScene("building").map; }

/// The map without any graph vertex on connection `c` (and the edges that used them).
Map withoutVerticesOn(const Map& map, int c) {
  Map out = map;
  std::vector<int> new_index(map.vertices.size(), -1);
  out.vertices.clear();
  for (std::size_t v = 0; v < map.vertices.size(); ++v) {
    if (map.vertices[v].connection == c) continue;
    new_index[v] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(map.vertices[v]);
  }
  out.edges.clear();
  for (GraphEdge e : map.edges) {
    if (new_index[static_cast<std::size_t>(e.vertex_a)] < 0 || new_index[static_cast<std::size_t>(e.vertex_b)] < 0) continue;
    e.vertex_a = new_index[static_cast<std::size_t>(e.vertex_a)];
    e.vertex_b = new_index[static_cast<std::size_t>(e.vertex_b)];
    out.edges.push_back(e);
  }
  out.connections[static_cast<std::size_t>(c)].status = JoinStatus::kBlocked;
  return out;
}

TEST(MapDiff, TheSameMapHasNoChange) {
  const MapDiff d = diffMaps(building(), building());
  EXPECT_FALSE(d.any_change()) << diffText(d);
  EXPECT_EQ(d.planes_same, static_cast<int>(building().planes.size()));
  EXPECT_EQ(d.connections_same, static_cast<int>(building().connections.size()));
  EXPECT_GE(d.storeys.size(), 1u) << "the building has storeys";
  for (const StoreyReach& r : d.storeys) EXPECT_EQ(r.old_joined, r.new_joined);
}

TEST(MapDiff, ACutConnectionIsReportedWithTheStoreysItDisconnects) {
  const Map& m = building();
  // Cut every joined connection in turn; a cut the storeys depend on (the oracle: the
  // storeys' reachability computed on the cut map directly) must show up as lost reach.
  int cuts_that_disconnect = 0;
  for (std::size_t c = 0; c < m.connections.size(); ++c) {
    if (m.connections[c].status != JoinStatus::kJoined) continue;
    const Map cut = withoutVerticesOn(m, static_cast<int>(c));
    const MapDiff d = diffMaps(m, cut);
    ASSERT_EQ(d.connections_changed.size(), 1u) << "connection " << c << ":\n" << diffText(d);
    EXPECT_EQ(d.connections_changed[0].old_connection, static_cast<int>(c));
    EXPECT_EQ(d.connections_changed[0].new_status, JoinStatus::kBlocked);
    EXPECT_EQ(d.planes_same, static_cast<int>(m.planes.size()));
    int lost = 0;
    for (const StoreyReach& r : d.storeys) {
      const bool joined_now = reachablePlanes(cut, r.old_a).count(r.old_b) > 0;  // planes keep their ids
      EXPECT_EQ(r.new_joined, joined_now) << "connection " << c;
      lost += r.old_joined && !joined_now ? 1 : 0;
    }
    EXPECT_EQ(d.reach_lost(), lost);
    if (lost > 0) {
      ++cuts_that_disconnect;
      EXPECT_NE(diffText(d).find("reachability lost"), std::string::npos);
    }
  }
  EXPECT_GE(cuts_that_disconnect, 1) << "no single connection disconnects the building's storeys";
}

TEST(MapDiff, ARemovedPlaneAndAShrunkenOneAreReported) {
  Map changed = building();
  // The last plane goes (with its connections and the graph on them), another loses most of
  // its Safe cells.
  const int gone = static_cast<int>(changed.planes.size()) - 1;
  Map without = changed;
  without.planes.pop_back();
  without.connections.clear();
  for (const Connection& c : changed.connections) {
    if (c.plane_a != gone && c.plane_b != gone) without.connections.push_back(c);
  }
  without.vertices.clear();
  without.edges.clear();  // the graph is not compared plane by plane: cleared, every storey pair is lost
  int shrunk = 0;
  for (std::size_t p = 0; p < without.planes.size(); ++p) {
    if (without.planes[p].kind == PlaneKind::kFloor) {
      shrunk = static_cast<int>(p);
      break;
    }
  }
  auto& states = without.planes[static_cast<std::size_t>(shrunk)].grid.states;
  int kept = 0;
  for (auto& s : states) {
    if (s == static_cast<std::uint8_t>(CellState::kSafe) && (kept++ % 4) != 0) s = static_cast<std::uint8_t>(CellState::kOccupied);
  }
  const MapDiff d = diffMaps(building(), without);
  ASSERT_EQ(d.planes_removed.size(), 1u) << diffText(d);
  EXPECT_EQ(d.planes_removed[0].old_plane, gone);
  ASSERT_EQ(d.planes_changed.size(), 1u) << diffText(d);
  EXPECT_EQ(d.planes_changed[0].old_plane, shrunk);
  EXPECT_NEAR(d.planes_changed[0].new_area_m2, 0.25 * d.planes_changed[0].old_area_m2, 0.05 * d.planes_changed[0].old_area_m2);
  EXPECT_TRUE(d.planes_added.empty());
  int touching_gone = 0;
  for (const Connection& c : building().connections) touching_gone += c.plane_a == gone || c.plane_b == gone ? 1 : 0;
  EXPECT_EQ(static_cast<int>(d.connections_removed.size()), touching_gone);
  int old_joined = 0;
  for (const StoreyReach& r : d.storeys) old_joined += r.old_joined ? 1 : 0;
  EXPECT_EQ(d.reach_lost(), old_joined);
}

}  // namespace
}  // namespace planemap
