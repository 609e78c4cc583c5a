// The content hash of format 1.2 (see map_io.hpp): SHA-256 over a fixed little-endian
// serialisation of everything readMap reads into a Map. Knows nothing of HDF5.
#include <cstring>

#include "planemap/common/map_io.hpp"
#include "planemap/crypto/sha256.hpp"

namespace planemap {
namespace {

class ContentHasher {
 public:
  void u8(std::uint8_t v) { sha_.update(&v, 1); }
  void i32(std::int32_t v) { le(static_cast<std::uint32_t>(v), 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    le(bits, 8);
  }
  void f64s(const double* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) f64(v[i]);
  }
  /// A string as the reader gets it back: up to its first NUL (HDF5 fixed-length strings end there).
  void str(const std::string& s) {
    const std::size_t n = std::strlen(s.c_str());
    u64(n);
    sha_.update(s.data(), n);
  }
  void floats(const std::vector<float>& v) {
    unsigned char buf[4096];
    std::size_t fill = 0;
    for (float f : v) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, 4);
      for (int k = 0; k < 4; ++k) buf[fill++] = static_cast<unsigned char>(bits >> (8 * k));
      if (fill == sizeof(buf)) {
        sha_.update(buf, fill);
        fill = 0;
      }
    }
    sha_.update(buf, fill);
  }
  void bytes(const std::vector<std::uint8_t>& v) { sha_.update(v.data(), v.size()); }
  std::string hex() { return sha_.hex(); }

 private:
  void le(std::uint64_t v, int n) {
    unsigned char b[8];
    for (int k = 0; k < n; ++k) b[k] = static_cast<unsigned char>(v >> (8 * k));
    sha_.update(b, static_cast<std::size_t>(n));
  }
  Sha256 sha_;
};

}  // namespace

std::string mapContentSha256(const Map& map, int format_major, int format_minor) {
  ContentHasher h;
  h.str("planemap content hash 1");  // names this serialisation
  h.i32(format_major);
  h.i32(format_minor);
  h.str(map.meta.frame_id);
  h.str(map.meta.compiler_version);
  h.u64(map.meta.input_sha256.size());
  for (const std::string& s : map.meta.input_sha256) h.str(s);
  h.str(map.meta.config_yaml);
  h.f64s(map.meta.up.data(), 3);
  h.u64(map.planes.size());
  for (const Plane& p : map.planes) {
    h.i32(p.id);
    h.u8(static_cast<std::uint8_t>(p.kind));
    h.f64(p.inclination_rad);
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> T = p.world_from_plane.matrix();
    h.f64s(T.data(), 16);
    h.u64(p.polygon.size());
    for (const Vec2& v : p.polygon) h.f64s(v.data(), 2);
    h.f64s(p.grid.origin_m.data(), 2);
    h.f64(p.grid.resolution_m);
    h.i32(p.grid.rows);
    h.i32(p.grid.cols);
    h.u64(p.grid.states.size());
    h.bytes(p.grid.states);
    h.u64(p.grid.esdf_m.size());
    h.floats(p.grid.esdf_m);
  }
  h.u64(map.connections.size());
  for (const Connection& c : map.connections) {
    h.i32(c.plane_a);
    h.i32(c.plane_b);
    h.f64s(c.endpoint0.data(), 3);
    h.f64s(c.endpoint1.data(), 3);
    h.u8(static_cast<std::uint8_t>(c.status));
  }
  h.u64(map.vertices.size());
  for (const GraphVertex& v : map.vertices) {
    h.i32(v.connection);
    h.f64s(v.position.data(), 3);
  }
  h.u64(map.edges.size());
  for (const GraphEdge& e : map.edges) {
    h.i32(e.vertex_a);
    h.i32(e.vertex_b);
    h.i32(e.plane);
    h.f64(e.cost_m);
  }
  return h.hex();
}

}  // namespace planemap
