// HDF5 writing of .pmap files (reading: map_read.cpp). With map_read.cpp and map_hdf5.cpp the
// only translation units of planemap::common that include HDF5. Every dataset is chunked with
// shuffle + deflate + Fletcher32; from format 1.2 the file is HDF5's latest format (checksums
// on the superblock, object headers, attributes and chunk indices) and /:content_sha256 holds
// the content hash. Object modification times are not stored, so the same map gives the
// same bytes.
#include "planemap/common/map_io.hpp"

#include <H5Cpp.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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
    const int version[2] = {kFormatVersionMajor, cfg.format_minor};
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
  if (cfg.format_minor >= kFirstHashedFormatMinor) {
    writeStringAttr(root, "content_sha256", mapContentSha256(map, kFormatVersionMajor, cfg.format_minor));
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

/// Removes the temporary files earlier writers of `target` left when they were killed
/// (`<name>.tmp<PID>` of a process that no longer runs).
void removeStaleTemporaries(const fs::path& dir, const fs::path& target) {
  const std::string prefix = target.filename().string() + ".tmp";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::error_code rm;
    fs::remove(it->path(), rm);
  }
}

/// The signature block of an unsigned map (schemas/pmap_v1.md): the tag, then zeros.
bool writeUnsignedBlock(const std::string& path) {
  std::string block(kSignatureBlockBytes, '\0');
  const std::string tag = detail::signatureBlockTag();
  block.replace(0, tag.size(), tag);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::pwrite(fd, block.data(), block.size(), 0) == static_cast<ssize_t>(block.size());
  return (::close(fd) == 0) && ok;
}

/// fsync of a closed file by path; true on success.
bool syncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

Status writeMap(const Map& map, const std::string& path, const MapWriteConfig& config) {
  const Status valid = validateMap(map);
  if (!valid.ok()) return Status(valid.code(), "refusing to write an invalid map: " + valid.message());
  if (config.deflate_level < 0 || config.deflate_level > 9) {
    return Status(StatusCode::kInvalidArgument, "deflate_level must be in 0..9");
  }
  if (config.format_minor < 1 || config.format_minor > kFormatVersionMinor) {
    return Status(StatusCode::kInvalidArgument, "format_minor must be in 1.." + std::to_string(kFormatVersionMinor) + " (try " +
                                                    std::to_string(kFormatVersionMinor) + ", the default)");
  }
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Status(StatusCode::kIoError, "cannot write '" + path + "': folder '" + dir.string() + "' does not exist");
  }
  removeStaleTemporaries(dir, target);
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  H5::Exception::dontPrint();
  try {
    // Format 1.2: HDF5's latest file format (1.10's), whose metadata carries checksums. 1.1:
    // the library's default, the oldest format, as earlier builds wrote it.
    H5::FileAccPropList fapl;
    if (config.format_minor >= kFirstHashedFormatMinor) fapl.setLibverBounds(H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    // No times in the root group's object header either (the latest format's object headers
    // store them): the same map gives the same bytes.
    H5::FileCreatPropList fcpl;
    H5Pset_obj_track_times(fcpl.getId(), 0);
    // Format 1.3: HDF5 starts after a userblock, the signature block planemapc sign fills in.
    const bool signable = config.format_minor >= kFirstSignableFormatMinor;
    if (signable) fcpl.setUserblock(kSignatureBlockBytes);
    H5::H5File file(tmp, H5F_ACC_TRUNC, fcpl, fapl);
    writeContents(file, map, config);
    file.close();
    if (signable && !writeUnsignedBlock(tmp)) {
      fs::remove(tmp, ec);
      return Status(StatusCode::kIoError, "cannot write '" + path + "': the signature block cannot be written");
    }
  } catch (const H5::Exception& e) {
    fs::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot write '" + path + "': " + e.getDetailMsg());
  } catch (const std::exception& e) {  // bad_alloc and the like: no partial file either
    fs::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot write '" + path + "': " + e.what());
  }
  // The bytes on disk before the name: a crash after the rename must not leave an empty map.
  if (!syncFile(tmp)) {
    fs::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot write '" + path + "': fsync of the new file failed");
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot move the new map into place at '" + path + "'");
  }
  return Status::Ok();
}

Map loadMapOrThrow(const std::string& path) { return loadMapOrThrow(path, MapReadOptions{}); }

Map loadMapOrThrow(const std::string& path, const MapReadOptions& options) {
  Map map;
  const Status s = readMap(path, &map, options);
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
