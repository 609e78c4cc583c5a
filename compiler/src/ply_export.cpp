#include "planemap/compiler/ply_export.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "file_output.hpp"
#include "planemap/compiler/render.hpp"

namespace planemap::compiler {
namespace {

/// Collects the bytes of a binary little-endian PLY and writes header + body atomically.
class PlyWriter {
 public:
  void element(const std::string& name, std::size_t count, const std::string& properties) {
    header_ << "element " << name << " " << count << "\n" << properties;
  }
  template <typename T>
  void put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    body_.append(b, sizeof(T));
  }
  void putColoured(const Vec3& p, const unsigned char bgr[3]) {
    put(static_cast<float>(p.x()));
    put(static_cast<float>(p.y()));
    put(static_cast<float>(p.z()));
    put(bgr[2]);
    put(bgr[1]);
    put(bgr[0]);
  }
  Status write(const std::string& path, const std::string& comment) const {
    return writeFileAtomically(path, "ply\nformat binary_little_endian 1.0\ncomment " + comment + "\n" + header_.str() +
                                         "end_header\n" + body_);
  }

 private:
  std::ostringstream header_;
  std::string body_;
};

const char* kXyzRgb =
    "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";

}  // namespace

Status writePlanesPly(const Map& map, const std::string& path) {
  struct Face {
    int a, b, c, plane;
  };
  Vec3List vertices;
  std::vector<int> vertex_plane;
  std::vector<Face> faces;
  for (std::size_t pi = 0; pi < map.planes.size(); ++pi) {
    const CellMesh mesh = drivableMesh(map.planes[pi]);
    const int base = static_cast<int>(vertices.size());
    vertices.insert(vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
    vertex_plane.insert(vertex_plane.end(), mesh.vertices.size(), static_cast<int>(pi));
    for (std::size_t t = 0; t + 2 < mesh.triangles.size(); t += 3)
      faces.push_back({base + mesh.triangles[t], base + mesh.triangles[t + 1], base + mesh.triangles[t + 2], static_cast<int>(pi)});
  }
  PlyWriter w;
  w.element("vertex", vertices.size(), kXyzRgb);
  w.element("face", faces.size(), "property list uchar int vertex_indices\nproperty int plane\n");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    unsigned char bgr[3];
    kindColour(map.planes[static_cast<std::size_t>(vertex_plane[i])].kind, bgr);
    w.putColoured(vertices[i], bgr);
  }
  for (const Face& f : faces) {
    w.put(static_cast<unsigned char>(3));
    w.put(f.a);
    w.put(f.b);
    w.put(f.c);
    w.put(f.plane);
  }
  return w.write(path, "planemap planes: Safe and Interline cells, coloured by kind (floor, ramp, stair)");
}

Status writeEsdfPly(const Map& map, const std::string& path, double esdf_max_m) {
  std::size_t n = 0;
  for (const Plane& p : map.planes) n += p.grid.size();
  PlyWriter w;
  w.element("vertex", n, std::string(kXyzRgb) + "property float esdf\nproperty int plane\n");
  for (std::size_t pi = 0; pi < map.planes.size(); ++pi) {
    const Plane& p = map.planes[pi];
    for (int r = 0; r < p.grid.rows; ++r)
      for (int c = 0; c < p.grid.cols; ++c) {
        const Vec2 xy = p.grid.cellCenter(r, c);
        const double d = p.grid.esdf_m[p.grid.index(r, c)];
        unsigned char bgr[3];
        esdfColour(d, esdf_max_m, bgr);
        w.putColoured(p.world_from_plane * Vec3(xy.x(), xy.y(), 0.0), bgr);
        w.put(static_cast<float>(d));
        w.put(static_cast<int>(pi));
      }
  }
  return w.write(path, "planemap ESDF: a point per cell, coloured by distance to the nearest obstacle");
}

Status writeGraphPly(const Map& map, const std::string& path) {
  PlyWriter w;
  w.element("vertex", map.vertices.size(), std::string(kXyzRgb) + "property int connection\n");
  w.element("edge", map.edges.size(), "property int vertex1\nproperty int vertex2\nproperty float cost\nproperty int plane\n");
  const unsigned char red[3] = {40, 40, 230};
  for (const GraphVertex& v : map.vertices) {
    w.putColoured(v.position, red);
    w.put(v.connection);
  }
  for (const GraphEdge& e : map.edges) {
    w.put(e.vertex_a);
    w.put(e.vertex_b);
    w.put(static_cast<float>(e.cost_m));
    w.put(e.plane);
  }
  return w.write(path, "planemap plane graph: vertices on connection lines, edges = in-plane paths");
}

Status writeTrajectoryPly(const TrajectoryFile& t, const std::string& path, double v_max) {
  PlyWriter w;
  w.element("vertex", t.samples.size(), std::string(kXyzRgb) + "property float t\nproperty float speed\nproperty int plane\n");
  w.element("edge", t.samples.empty() ? 0 : t.samples.size() - 1, "property int vertex1\nproperty int vertex2\n");
  for (const TrajectorySample& s : t.samples) {
    unsigned char bgr[3];
    speedColour(std::abs(s.v), v_max, bgr);
    w.putColoured(s.position, bgr);
    w.put(static_cast<float>(s.t));
    w.put(static_cast<float>(std::abs(s.v)));
    w.put(s.plane);
  }
  for (std::size_t i = 1; i < t.samples.size(); ++i) {
    w.put(static_cast<int>(i - 1));
    w.put(static_cast<int>(i));
  }
  return w.write(path, "planemap trajectory: samples coloured by speed");
}

}  // namespace planemap::compiler
