#include "test_support.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "planemap/common/geometry.hpp"

namespace planemap::testing {

Map makeTestMap() {
  Map map;
  map.meta.frame_id = "map";
  map.meta.compiler_version = "test";
  map.meta.input_sha256 = {"00ff", "abcd"};
  map.meta.config_yaml = "voxel_size_m: 0.05\n";
  for (int i = 0; i < 2; ++i) {
    Plane p;
    p.id = i;
    p.kind = i == 0 ? PlaneKind::kFloor : PlaneKind::kRamp;
    const Vec3 n = i == 0 ? Vec3::UnitZ() : Vec3(-0.2, 0.0, 1.0).normalized();
    p.inclination_rad = inclinationRad(n);
    p.world_from_plane = makePlaneFrame(n, Vec3::UnitX(), Vec3(i * 5.0, 1.0, 0.5 * i));
    p.polygon = {Vec2(-2, -1), Vec2(2, -1), Vec2(2, 1), Vec2(-2, 1)};
    p.grid.resolution_m = 0.1;
    p.grid.rows = 20 + i;
    p.grid.cols = 40;
    p.grid.origin_m = Vec2(-2.0, -1.0);
    p.grid.states.resize(p.grid.size());
    p.grid.esdf_m.resize(p.grid.size());
    for (std::size_t k = 0; k < p.grid.size(); ++k) {
      p.grid.states[k] = static_cast<std::uint8_t>(k % kNumCellStates);
      p.grid.esdf_m[k] = 0.01f * static_cast<float>(k % 97) - 0.2f;
    }
    map.planes.push_back(p);
  }
  map.connections.push_back(Connection{0, 1, Vec3(2.5, 0, 0), Vec3(2.5, 2, 0)});
  map.vertices.push_back(GraphVertex{0, Vec3(2.5, 1, 0)});
  map.vertices.push_back(GraphVertex{0, Vec3(2.5, 1.5, 0)});
  map.edges.push_back(GraphEdge{0, 1, 0, 0.5});
  return map;
}

std::string scratchDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(PLANEMAP_BINARY_DIR) / "test_tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace planemap::testing
