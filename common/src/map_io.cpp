// HDF5 reading and writing of .pmap files. The only translation unit of planemap::common that
// includes H5Cpp.h. Every dataset is chunked with shuffle + deflate + Fletcher32; object
// modification times are not stored, so the same map gives the same bytes.
#include "planemap/common/map_io.hpp"

#include <H5Cpp.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <system_error>

#include "planemap/common/map_layout.hpp"

namespace planemap {
namespace {

namespace fs = std::filesystem;

std::string planeGroupName(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06zu", i);
  return buf;
}

// ---------------------------------------------------------------- writing helpers

H5::Group createGroup(H5::Group& parent, const std::string& name) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, 0);
  const hid_t id = H5Gcreate2(parent.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (id < 0) throw H5::GroupIException("createGroup", "cannot create group " + name);
  H5::Group g(id);  // the wrapper takes its own reference
  H5Gclose(id);
  return g;
}

void writeDataset(H5::Group& g, const std::string& name, const H5::PredType& file_type,
                  const H5::PredType& mem_type, const std::vector<hsize_t>& dims, const void* data,
                  const MapWriteConfig& cfg) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList dcpl;
  H5Pset_obj_track_times(dcpl.getId(), 0);
  hsize_t elements = 1;
  for (hsize_t d : dims) elements *= d;
  if (elements > 0) {
    // Chunks of at most ~256 Ki elements, whole rows of the leading dimension.
    std::vector<hsize_t> chunk = dims;
    const hsize_t row = elements / dims[0];
    const hsize_t max_rows = std::max<hsize_t>(1, (hsize_t{1} << 18) / std::max<hsize_t>(row, 1));
    chunk[0] = std::min(dims[0], max_rows);
    dcpl.setChunk(static_cast<int>(chunk.size()), chunk.data());
    // Fletcher32 goes last, so it covers the stored (compressed) bytes and is the first
    // filter checked on reading.
    dcpl.setShuffle();
    if (cfg.deflate_level > 0) dcpl.setDeflate(cfg.deflate_level);
    if (cfg.checksums) dcpl.setFletcher32();
  }
  H5::DataSet ds = g.createDataSet(name, file_type, space, dcpl);
  if (elements > 0) ds.write(data, mem_type);
}

template <typename T>
void writeScalarAttr(H5::H5Object& obj, const std::string& name, const H5::PredType& type, T value) {
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, &value);
}

void writeStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, value.size() + 1);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value.c_str());
}

void writeContents(H5::H5File& file, const Map& map, const MapWriteConfig& cfg) {
  H5::Group root = file.openGroup("/");
  writeStringAttr(root, "format", kFormatTag);
  {
    const int version[2] = {kFormatVersionMajor, kFormatVersionMinor};
    const hsize_t two = 2;
    H5::Attribute a = root.createAttribute("format_version", H5::PredType::STD_I32LE, H5::DataSpace(1, &two));
    a.write(H5::PredType::NATIVE_INT, version);
  }
  writeStringAttr(root, "units", "m");
  writeStringAttr(root, "frame_id", map.meta.frame_id);
  writeStringAttr(root, "compiler_version", map.meta.compiler_version);
  std::string shas;
  for (std::size_t i = 0; i < map.meta.input_sha256.size(); ++i) {
    shas += (i ? "\n" : "") + map.meta.input_sha256[i];
  }
  writeStringAttr(root, "input_sha256", shas);
  writeStringAttr(root, "config_yaml", map.meta.config_yaml);
  {
    const hsize_t three = 3;
    H5::Attribute a = root.createAttribute("up", H5::PredType::IEEE_F64LE, H5::DataSpace(1, &three));
    a.write(H5::PredType::NATIVE_DOUBLE, map.meta.up.data());
  }

  H5::Group planes = createGroup(root, "planes");
  writeScalarAttr(planes, "count", H5::PredType::STD_I32LE, static_cast<int>(map.planes.size()));
  for (std::size_t i = 0; i < map.planes.size(); ++i) {
    const Plane& p = map.planes[i];
    H5::Group g = createGroup(planes, planeGroupName(i));
    writeScalarAttr(g, "id", H5::PredType::STD_I32LE, p.id);
    writeStringAttr(g, "kind", toString(p.kind));
    writeScalarAttr(g, "inclination_rad", H5::PredType::IEEE_F64LE, p.inclination_rad);
    writeScalarAttr(g, "resolution_m", H5::PredType::IEEE_F64LE, p.grid.resolution_m);
    writeScalarAttr(g, "rows", H5::PredType::STD_I32LE, p.grid.rows);
    writeScalarAttr(g, "cols", H5::PredType::STD_I32LE, p.grid.cols);
    // Row-major 4x4 (Eigen is column-major: transpose on the way out).
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> T = p.world_from_plane.matrix();
    writeDataset(g, "world_from_plane", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, {4, 4}, T.data(), cfg);
    std::vector<double> poly;
    for (const Vec2& v : p.polygon) {
      poly.push_back(v.x());
      poly.push_back(v.y());
    }
    writeDataset(g, "polygon", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, {p.polygon.size(), 2},
                 poly.data(), cfg);
    writeDataset(g, "grid_origin", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, {2},
                 p.grid.origin_m.data(), cfg);
    const std::vector<hsize_t> gdims = {static_cast<hsize_t>(p.grid.rows), static_cast<hsize_t>(p.grid.cols)};
    writeDataset(g, "states", H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, gdims, p.grid.states.data(), cfg);
    writeDataset(g, "esdf", H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT, gdims, p.grid.esdf_m.data(), cfg);
  }

  H5::Group conn = createGroup(root, "connections");
  std::vector<int> pairs;
  std::vector<double> ends;
  std::vector<std::uint8_t> status;
  for (const Connection& c : map.connections) {
    status.push_back(static_cast<std::uint8_t>(c.status));
    pairs.push_back(c.plane_a);
    pairs.push_back(c.plane_b);
    for (int k = 0; k < 3; ++k) ends.push_back(c.endpoint0[k]);
    for (int k = 0; k < 3; ++k) ends.push_back(c.endpoint1[k]);
  }
  const hsize_t nc = map.connections.size();
  writeDataset(conn, "planes", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT, {nc, 2}, pairs.data(), cfg);
  writeDataset(conn, "endpoints", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, {nc, 2, 3}, ends.data(),
               cfg);
  writeDataset(conn, "status", H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, {nc}, status.data(), cfg);

  H5::Group graph = createGroup(root, "graph");
  std::vector<double> vpos;
  std::vector<int> vconn;
  for (const GraphVertex& v : map.vertices) {
    for (int k = 0; k < 3; ++k) vpos.push_back(v.position[k]);
    vconn.push_back(v.connection);
  }
  std::vector<int> evert, eplane;
  std::vector<double> ecost;
  for (const GraphEdge& e : map.edges) {
    evert.push_back(e.vertex_a);
    evert.push_back(e.vertex_b);
    eplane.push_back(e.plane);
    ecost.push_back(e.cost_m);
  }
  const hsize_t nv = map.vertices.size(), ne = map.edges.size();
  writeDataset(graph, "vertex_positions", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, {nv, 3},
               vpos.data(), cfg);
  writeDataset(graph, "vertex_connection", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT, {nv}, vconn.data(),
               cfg);
  writeDataset(graph, "edge_vertices", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT, {ne, 2}, evert.data(),
               cfg);
  writeDataset(graph, "edge_plane", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT, {ne}, eplane.data(), cfg);
  writeDataset(graph, "edge_cost", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, {ne}, ecost.data(), cfg);
}

// ---------------------------------------------------------------- reading helpers

/// Thrown inside the reader only; converted to a Status at readMap's edge.
struct ReadFailure {
  Status status;
};

[[noreturn]] void failRead(StatusCode code, const std::string& message) { throw ReadFailure{Status(code, message)}; }

bool dtypeMatches(const H5::DataType& t, LayoutDtype want, std::string* got) {
  const H5T_class_t cls = t.getClass();
  const std::size_t size = t.getSize();
  if (cls == H5T_STRING) *got = "string";
  else if (cls == H5T_INTEGER) *got = (H5Tget_sign(t.getId()) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * size);
  else if (cls == H5T_FLOAT) *got = "float" + std::to_string(8 * size);
  else *got = "class " + std::to_string(static_cast<int>(cls));
  return *got == toString(want);
}

std::vector<hsize_t> extentOf(const H5::DataSpace& space) {
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(0, space.getSimpleExtentNdims())));
  if (!dims.empty()) space.getSimpleExtentDims(dims.data());
  return dims;
}

std::string dimsText(const std::vector<hsize_t>& d) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < d.size(); ++i) s << (i ? "," : "") << d[i];
  s << "]";
  return s.str();
}

long readIntAttr(const H5::H5Object& obj, const std::string& where, const std::string& name) {
  if (!obj.attrExists(name)) failRead(StatusCode::kMissingData, where + ":" + name + " is missing");
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_INTEGER || a.getSpace().getSimpleExtentNpoints() != 1) {
    failRead(StatusCode::kBadShape, where + ":" + name + " is not an integer scalar");
  }
  long v = 0;
  a.read(H5::PredType::NATIVE_LONG, &v);
  return v;
}

double readDoubleAttr(const H5::H5Object& obj, const std::string& where, const std::string& name) {
  H5::Attribute a = obj.openAttribute(name);
  double v = 0;
  a.read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}

std::string readStringAttr(const H5::H5Object& obj, const std::string& where, const std::string& name) {
  if (!obj.attrExists(name)) failRead(StatusCode::kMissingData, where + ":" + name + " is missing");
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_STRING) failRead(StatusCode::kBadShape, where + ":" + name + " is not a string");
  std::string s;
  a.read(a.getStrType(), s);
  return s;
}

/// Concrete path of a layout path for plane index i.
std::string concretePath(const std::string& path, std::size_t plane) {
  const std::string token = "{plane}";
  const auto at = path.find(token);
  if (at == std::string::npos) return path;
  return path.substr(0, at) + planeGroupName(plane) + path.substr(at + token.size());
}

/// Checks one layout entry against the open file; binds shape symbols per group.
void checkEntry(H5::H5File& file, const LayoutEntry& e, const std::string& path,
                std::map<std::string, long>* symbols) {
  if (e.kind == LayoutKind::kGroup) {
    if (path != "/" && !H5Lexists(file.getId(), path.c_str(), H5P_DEFAULT)) {
      failRead(StatusCode::kMissingData, "group " + path + " is missing");
    }
    H5O_info_t info;
    if (H5Oget_info_by_name(file.getId(), path.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_GROUP) {
      failRead(StatusCode::kBadShape, path + " is not a group");
    }
    return;
  }
  if (e.kind == LayoutKind::kAttribute) {
    H5::Group g = file.openGroup(path);
    if (!g.attrExists(e.name)) {
      if (e.optional) return;
      failRead(StatusCode::kMissingData, path + ":" + e.name + " is missing");
    }
    H5::Attribute a = g.openAttribute(e.name);
    std::string got;
    if (!dtypeMatches(a.getDataType(), e.dtype, &got)) {
      failRead(StatusCode::kBadShape, path + ":" + e.name + " has dtype " + got + ", expected " + toString(e.dtype));
    }
    const H5::DataSpace space = a.getSpace();
    if (e.scalar) {
      if (space.getSimpleExtentType() != H5S_SCALAR) failRead(StatusCode::kBadShape, path + ":" + e.name + " is not a scalar");
    } else {
      const auto dims = extentOf(space);
      bool match = dims.size() == e.shape.size();
      for (std::size_t k = 0; match && k < dims.size(); ++k) match = std::to_string(dims[k]) == e.shape[k];
      if (!match) failRead(StatusCode::kBadShape, path + ":" + e.name + " has shape " + dimsText(dims));
    }
    return;
  }
  // Dataset.
  if (!H5Lexists(file.getId(), path.c_str(), H5P_DEFAULT)) {
    if (e.optional) return;
    failRead(StatusCode::kMissingData, "dataset " + path + " is missing");
  }
  H5O_info_t info;
  if (H5Oget_info_by_name(file.getId(), path.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_DATASET) {
    failRead(StatusCode::kBadShape, path + " is not a dataset");
  }
  H5::DataSet ds = file.openDataSet(path);
  std::string got;
  if (!dtypeMatches(ds.getDataType(), e.dtype, &got)) {
    failRead(StatusCode::kBadShape, path + " has dtype " + got + ", expected " + toString(e.dtype));
  }
  const auto dims = extentOf(ds.getSpace());
  std::string want = "[";
  for (std::size_t k = 0; k < e.shape.size(); ++k) want += (k ? "," : "") + e.shape[k];
  want += "]";
  if (dims.size() != e.shape.size()) {
    failRead(StatusCode::kBadShape, path + " has shape " + dimsText(dims) + ", expected " + want);
  }
  const std::string group = path.substr(0, path.rfind('/'));
  H5::Group g = file.openGroup(group.empty() ? "/" : group);
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const std::string& tok = e.shape[k];
    long expected = -1;
    if (std::isdigit(static_cast<unsigned char>(tok[0]))) {
      expected = std::stol(tok);
    } else if (g.attrExists(tok)) {
      expected = readIntAttr(g, group, tok);
    } else {
      const std::string key = group + "#" + tok;
      auto it = symbols->find(key);
      if (it == symbols->end()) it = symbols->emplace(key, static_cast<long>(dims[k])).first;
      expected = it->second;
    }
    if (static_cast<long>(dims[k]) != expected) {
      failRead(StatusCode::kBadShape, path + " has shape " + dimsText(dims) + ", expected " + want + " with " + tok +
                                          " = " + std::to_string(expected));
    }
  }
}

void checkLayout(H5::H5File& file, std::size_t num_planes) {
  std::map<std::string, long> symbols;
  for (const LayoutEntry& e : mapLayoutV1()) {
    if (e.path.find("{plane}") == std::string::npos) {
      checkEntry(file, e, e.path, &symbols);
    } else {
      for (std::size_t i = 0; i < num_planes; ++i) checkEntry(file, e, concretePath(e.path, i), &symbols);
    }
  }
}

/// True if the current HDF5 error stack reports a failed Fletcher32 checksum.
bool errorStackHasChecksumFailure() {
  bool found = false;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        const std::string desc = err->desc ? err->desc : "";
        if (desc.find("Fletcher32") != std::string::npos || desc.find("checksum") != std::string::npos) {
          *static_cast<bool*>(data) = true;
        }
        return 0;
      },
      &found);
  return found;
}

/// Reads a whole dataset, telling a checksum failure apart from other read errors.
void readDataset(H5::H5File& file, const std::string& path, const H5::PredType& mem_type, void* buffer,
                 std::size_t elements) {
  if (elements == 0) return;
  H5::DataSet ds = file.openDataSet(path);
  if (H5Dread(ds.getId(), mem_type.getId(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer) < 0) {
    if (errorStackHasChecksumFailure()) {
      failRead(StatusCode::kChecksumFailed, path + ": Fletcher32 checksum does not match (corrupted data)");
    }
    failRead(StatusCode::kIoError, path + ": cannot be read (truncated or corrupted file)");
  }
}

std::size_t extentElements(H5::H5File& file, const std::string& path, std::size_t dim) {
  const auto dims = extentOf(file.openDataSet(path).getSpace());
  return static_cast<std::size_t>(dims.at(dim));
}

void readContents(H5::H5File& file, Map* out) {
  H5::Group root = file.openGroup("/");
  const std::string format = readStringAttr(root, "/", "format");
  if (format != kFormatTag) failRead(StatusCode::kBadFormat, "/:format is '" + format + "', expected 'planemap'");
  if (!root.attrExists("format_version")) failRead(StatusCode::kMissingData, "/:format_version is missing");
  {
    H5::Attribute a = root.openAttribute("format_version");
    if (a.getTypeClass() != H5T_INTEGER || a.getSpace().getSimpleExtentNpoints() != 2) {
      failRead(StatusCode::kBadShape, "/:format_version is not two integers");
    }
    int version[2] = {0, 0};
    a.read(H5::PredType::NATIVE_INT, version);
    if (version[0] != kFormatVersionMajor) {
      failRead(StatusCode::kUnsupportedVersion, "/:format_version is " + std::to_string(version[0]) + "." +
                                                    std::to_string(version[1]) + "; this build reads major version " +
                                                    std::to_string(kFormatVersionMajor));
    }
  }
  if (!H5Lexists(file.getId(), "/planes", H5P_DEFAULT)) failRead(StatusCode::kMissingData, "group /planes is missing");
  const long count = readIntAttr(file.openGroup("/planes"), "/planes", "count");
  if (count < 0 || count > 1000000) failRead(StatusCode::kOutOfRange, "/planes:count is " + std::to_string(count));
  checkLayout(file, static_cast<std::size_t>(count));

  Map map;
  map.meta.frame_id = readStringAttr(root, "/", "frame_id");
  map.meta.compiler_version = readStringAttr(root, "/", "compiler_version");
  map.meta.config_yaml = readStringAttr(root, "/", "config_yaml");
  if (root.attrExists("up")) {  // format 1.1; the layout check has seen its dtype and shape
    root.openAttribute("up").read(H5::PredType::NATIVE_DOUBLE, map.meta.up.data());
  }
  {
    std::istringstream shas(readStringAttr(root, "/", "input_sha256"));
    std::string line;
    while (std::getline(shas, line)) if (!line.empty()) map.meta.input_sha256.push_back(line);
  }
  for (long i = 0; i < count; ++i) {
    const std::string base = "/planes/" + planeGroupName(static_cast<std::size_t>(i));
    H5::Group g = file.openGroup(base);
    Plane p;
    p.id = static_cast<int>(readIntAttr(g, base, "id"));
    const std::string kind = readStringAttr(g, base, "kind");
    if (!parsePlaneKind(kind, &p.kind)) failRead(StatusCode::kOutOfRange, base + ":kind is '" + kind + "' (floor|ramp|stair)");
    p.inclination_rad = readDoubleAttr(g, base, "inclination_rad");
    p.grid.resolution_m = readDoubleAttr(g, base, "resolution_m");
    p.grid.rows = static_cast<int>(readIntAttr(g, base, "rows"));
    p.grid.cols = static_cast<int>(readIntAttr(g, base, "cols"));
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> T;
    readDataset(file, base + "/world_from_plane", H5::PredType::NATIVE_DOUBLE, T.data(), 16);
    p.world_from_plane.matrix() = T;
    const std::size_t nv = extentElements(file, base + "/polygon", 0);
    std::vector<double> poly(2 * nv);
    readDataset(file, base + "/polygon", H5::PredType::NATIVE_DOUBLE, poly.data(), poly.size());
    for (std::size_t k = 0; k < nv; ++k) p.polygon.emplace_back(poly[2 * k], poly[2 * k + 1]);
    readDataset(file, base + "/grid_origin", H5::PredType::NATIVE_DOUBLE, p.grid.origin_m.data(), 2);
    p.grid.states.resize(p.grid.size());
    p.grid.esdf_m.resize(p.grid.size());
    readDataset(file, base + "/states", H5::PredType::NATIVE_UINT8, p.grid.states.data(), p.grid.size());
    readDataset(file, base + "/esdf", H5::PredType::NATIVE_FLOAT, p.grid.esdf_m.data(), p.grid.size());
    map.planes.push_back(std::move(p));
  }
  const std::size_t nc = extentElements(file, "/connections/planes", 0);
  std::vector<int> pairs(2 * nc);
  std::vector<double> ends(6 * nc);
  readDataset(file, "/connections/planes", H5::PredType::NATIVE_INT, pairs.data(), pairs.size());
  readDataset(file, "/connections/endpoints", H5::PredType::NATIVE_DOUBLE, ends.data(), ends.size());
  // Format 1.1 says why a line has no vertex; a 1.0 file's lines are joined if one lies on them.
  const bool has_status = H5Lexists(file.getId(), "/connections/status", H5P_DEFAULT) > 0;
  std::vector<std::uint8_t> status(nc, static_cast<std::uint8_t>(JoinStatus::kJoined));
  if (has_status) readDataset(file, "/connections/status", H5::PredType::NATIVE_UINT8, status.data(), status.size());
  for (std::size_t i = 0; i < nc; ++i) {
    Connection c;
    c.plane_a = pairs[2 * i];
    c.plane_b = pairs[2 * i + 1];
    c.endpoint0 = Vec3(ends[6 * i], ends[6 * i + 1], ends[6 * i + 2]);
    c.endpoint1 = Vec3(ends[6 * i + 3], ends[6 * i + 4], ends[6 * i + 5]);
    c.status = static_cast<JoinStatus>(status[i]);
    map.connections.push_back(c);
  }
  const std::size_t nv = extentElements(file, "/graph/vertex_positions", 0);
  std::vector<double> vpos(3 * nv);
  std::vector<int> vconn(nv);
  readDataset(file, "/graph/vertex_positions", H5::PredType::NATIVE_DOUBLE, vpos.data(), vpos.size());
  readDataset(file, "/graph/vertex_connection", H5::PredType::NATIVE_INT, vconn.data(), vconn.size());
  for (std::size_t i = 0; i < nv; ++i) {
    map.vertices.push_back(GraphVertex{vconn[i], Vec3(vpos[3 * i], vpos[3 * i + 1], vpos[3 * i + 2])});
  }
  const std::size_t ne = extentElements(file, "/graph/edge_plane", 0);
  std::vector<int> evert(2 * ne), eplane(ne);
  std::vector<double> ecost(ne);
  readDataset(file, "/graph/edge_vertices", H5::PredType::NATIVE_INT, evert.data(), evert.size());
  readDataset(file, "/graph/edge_plane", H5::PredType::NATIVE_INT, eplane.data(), eplane.size());
  readDataset(file, "/graph/edge_cost", H5::PredType::NATIVE_DOUBLE, ecost.data(), ecost.size());
  for (std::size_t i = 0; i < ne; ++i) map.edges.push_back(GraphEdge{evert[2 * i], evert[2 * i + 1], eplane[i], ecost[i]});

  const Status valid = validateMap(map);
  if (!valid.ok()) throw ReadFailure{valid};
  *out = std::move(map);
}

}  // namespace

Status writeMap(const Map& map, const std::string& path, const MapWriteConfig& config) {
  const Status valid = validateMap(map);
  if (!valid.ok()) return Status(valid.code(), "refusing to write an invalid map: " + valid.message());
  if (config.deflate_level < 0 || config.deflate_level > 9) {
    return Status(StatusCode::kInvalidArgument, "deflate_level must be in 0..9");
  }
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Status(StatusCode::kIoError, "cannot write '" + path + "': folder '" + dir.string() + "' does not exist");
  }
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  H5::Exception::dontPrint();
  try {
    H5::H5File file(tmp, H5F_ACC_TRUNC);
    writeContents(file, map, config);
    file.close();
  } catch (const H5::Exception& e) {
    fs::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot write '" + path + "': " + e.getDetailMsg());
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot move the new map into place at '" + path + "'");
  }
  return Status::Ok();
}

Status readMap(const std::string& path, Map* map) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status(StatusCode::kNotFound, path + ": no such file");
  if (!fs::is_regular_file(path, ec)) return Status(StatusCode::kIoError, path + ": not a regular file");
  H5::Exception::dontPrint();
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 <= 0) return Status(StatusCode::kBadFormat, path + ": not an HDF5 file");
  try {
    H5::H5File file;
    try {
      file.openFile(path, H5F_ACC_RDONLY);
    } catch (const H5::Exception&) {
      return Status(StatusCode::kBadFormat, path + ": HDF5 file cannot be opened (truncated or corrupted)");
    }
    readContents(file, map);
  } catch (const ReadFailure& f) {
    return Status(f.status.code(), path + ": " + f.status.message());
  } catch (const H5::Exception& e) {
    return Status(StatusCode::kIoError, path + ": " + e.getFuncName() + ": " + e.getDetailMsg());
  }
  return Status::Ok();
}

Map loadMapOrThrow(const std::string& path) {
  Map map;
  const Status s = readMap(path, &map);
  if (!s.ok()) throw Error(s);
  return map;
}

Status mapFileSizes(const std::string& path, MapFileSizes* sizes) {
  std::error_code ec;
  const auto total = fs::file_size(path, ec);
  if (ec) return Status(StatusCode::kNotFound, path + ": cannot stat");
  H5::Exception::dontPrint();
  try {
    H5::H5File file(path, H5F_ACC_RDONLY);
    auto sum = [&](const std::string& group) {
      std::size_t bytes = 0;
      std::vector<std::string> stack{group};
      while (!stack.empty()) {
        const std::string g = stack.back();
        stack.pop_back();
        H5::Group grp = file.openGroup(g);
        for (hsize_t i = 0; i < grp.getNumObjs(); ++i) {
          const std::string child = g + "/" + grp.getObjnameByIdx(i);
          const H5G_obj_t type = grp.getObjTypeByIdx(i);
          if (type == H5G_GROUP) stack.push_back(child);
          else if (type == H5G_DATASET) bytes += file.openDataSet(child).getStorageSize();
        }
      }
      return bytes;
    };
    sizes->planes = sum("/planes");
    sizes->connections = sum("/connections");
    sizes->graph = sum("/graph");
    sizes->total = static_cast<std::size_t>(total);
  } catch (const H5::Exception& e) {
    return Status(StatusCode::kIoError, path + ": " + e.getDetailMsg());
  }
  return Status::Ok();
}

}  // namespace planemap
