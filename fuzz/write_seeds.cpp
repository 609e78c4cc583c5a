// Writes the map loader's seed corpus into the folder given: small valid maps (two planes, a
// connection, vertices and an edge; one with empty tables; one uncompressed; one in format
// 1.1) by writeMap.
#include <cmath>
#include <cstdio>
#include <string>

#include "planemap/common/map_io.hpp"

namespace {

planemap::Map seedMap(int rows, int cols) {
  using planemap::Vec2;
  using planemap::Vec3;
  planemap::Map map;
  map.meta.compiler_version = "fuzz seed";
  map.meta.input_sha256 = {"00ff"};
  map.meta.config_yaml = "grid:\n  resolution_m: 0.1\n";
  for (int i = 0; i < 2; ++i) {
    planemap::Plane p;
    p.id = i;
    p.kind = i == 0 ? planemap::PlaneKind::kFloor : planemap::PlaneKind::kRamp;
    const double tilt = i == 0 ? 0.0 : 0.2;
    p.inclination_rad = tilt;
    p.world_from_plane.linear() = Eigen::AngleAxisd(tilt, Vec3::UnitY()).toRotationMatrix();
    p.world_from_plane.translation() = Vec3(5.0 * i, 1.0, 0.5 * i);
    p.polygon = {Vec2(-2, -1), Vec2(2, -1), Vec2(2, 1), Vec2(-2, 1)};
    p.grid.resolution_m = 0.1;
    p.grid.rows = rows;
    p.grid.cols = cols;
    p.grid.origin_m = Vec2(-2.0, -1.0);
    p.grid.states.resize(p.grid.size());
    p.grid.esdf_m.resize(p.grid.size());
    for (std::size_t k = 0; k < p.grid.size(); ++k) {
      p.grid.states[k] = static_cast<std::uint8_t>(k % planemap::kNumCellStates);
      p.grid.esdf_m[k] = 0.01f * static_cast<float>(k % 37) - 0.1f;
    }
    map.planes.push_back(p);
  }
  map.connections.push_back(planemap::Connection{0, 1, Vec3(2.5, 0, 0), Vec3(2.5, 2, 0)});
  map.vertices.push_back(planemap::GraphVertex{0, Vec3(2.5, 1, 0)});
  map.vertices.push_back(planemap::GraphVertex{0, Vec3(2.5, 1.5, 0)});
  map.edges.push_back(planemap::GraphEdge{0, 1, 0, 0.5});
  return map;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_write_seeds DIR\n");
    return 1;
  }
  const std::string dir = argv[1];
  planemap::Map empty = seedMap(4, 6);
  empty.connections.clear();
  empty.vertices.clear();
  empty.edges.clear();
  planemap::MapWriteConfig raw;
  raw.deflate_level = 0;
  planemap::MapWriteConfig v1_1;  // the format before content hashes: HDF5's oldest file format
  v1_1.format_minor = 1;
  const struct {
    const char* name;
    planemap::Map map;
    planemap::MapWriteConfig config;
  } seeds[] = {{"two_planes.pmap", seedMap(8, 12), {}},
               {"empty_tables.pmap", empty, {}},
               {"uncompressed.pmap", seedMap(5, 7), raw},
               {"format_1_1.pmap", seedMap(8, 12), v1_1}};
  for (const auto& s : seeds) {
    const planemap::Status st = planemap::writeMap(s.map, dir + "/" + s.name, s.config);
    if (!st.ok()) {
      std::fprintf(stderr, "fuzz_write_seeds: error: %s\n", st.toString().c_str());
      return 1;
    }
  }
  return 0;
}
