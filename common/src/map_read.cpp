// Reading .pmap files, trusting nothing in them. With map_io.cpp the only translation units of
// planemap::common that include HDF5. The order matters: every link is checked to be a hard
// link inside the file before any object is opened; every attribute's type class, string
// kind and dataspace before it is read; every dataset's dtype, shape, layout, filters and
// storage, and every declared size against MapLimits, before anything is allocated; every
// value by validateMap() after reading.
#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <new>
#include <sstream>
#include <system_error>

#include "map_bytes.hpp"
#include "map_hdf5.hpp"
#include "planemap/common/map_io.hpp"
#include "planemap/common/map_layout.hpp"
#include "planemap/common/map_signature.hpp"

namespace planemap {
namespace {

namespace fs = std::filesystem;
using detail::failRead;
using detail::Hid;
using detail::ReadFailure;

// ---------------------------------------------------------------- links

struct LinkScan {
  std::string bad_name;
  H5L_type_t bad_type = H5L_TYPE_HARD;
  long links = 0;
};

herr_t visitLink(hid_t, const char* name, const H5L_info_t* info, void* data) {
  auto* scan = static_cast<LinkScan*>(data);
  ++scan->links;
  if (info->type != H5L_TYPE_HARD) {
    scan->bad_name = name;
    scan->bad_type = info->type;
    return 1;  // stop
  }
  return 0;
}

/// Every link in the file is a hard link: the writer makes nothing else, and an external,
/// soft or user-defined link could name another file, a FIFO or another object.
void checkLinks(hid_t file) {
  LinkScan scan;
  if (H5Lvisit(file, H5_INDEX_NAME, H5_ITER_NATIVE, visitLink, &scan) < 0) {
    failRead(StatusCode::kBadFormat, "its links cannot be listed (corrupted file)");
  }
  if (!scan.bad_name.empty()) {
    const char* kind = scan.bad_type == H5L_TYPE_EXTERNAL ? "an external link (to another file)"
                       : scan.bad_type == H5L_TYPE_SOFT   ? "a soft link"
                                                          : "a user-defined link";
    failRead(StatusCode::kBadFormat, "/" + scan.bad_name + " is " + kind + "; a map holds hard links only");
  }
}

// ---------------------------------------------------------------- layout

std::string planeGroupName(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06zu", i);
  return buf;
}

std::string concretePath(const std::string& path, std::size_t plane) {
  const std::string token = "{plane}";
  const auto at = path.find(token);
  if (at == std::string::npos) return path;
  return path.substr(0, at) + planeGroupName(plane) + path.substr(at + token.size());
}

std::string dimsText(const std::vector<hsize_t>& d) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < d.size(); ++i) s << (i ? "," : "") << d[i];
  s << "]";
  return s.str();
}

detail::AttrKind attrKindOf(LayoutDtype d) {
  switch (d) {
    case LayoutDtype::kString: return detail::AttrKind::kString;
    case LayoutDtype::kFloat32:
    case LayoutDtype::kFloat64: return detail::AttrKind::kFloat;
    default: return detail::AttrKind::kInt;
  }
}

class LayoutChecker {
 public:
  LayoutChecker(hid_t file, hid_t lapl, const MapLimits& limits) : file_(file), lapl_(lapl), limits_(limits) {}

  void check(std::size_t num_planes) {
    for (const LayoutEntry& e : mapLayoutV1()) {
      if (e.path.find("{plane}") == std::string::npos) {
        checkEntry(e, e.path);
      } else {
        for (std::size_t i = 0; i < num_planes; ++i) checkEntry(e, concretePath(e.path, i));
      }
    }
  }

 private:
  bool exists(const std::string& path) const { return H5Lexists(file_, path.c_str(), lapl_) > 0; }

  void checkEntry(const LayoutEntry& e, const std::string& path) {
    if (e.kind == LayoutKind::kGroup) {
      if (path != "/" && !exists(path)) failRead(StatusCode::kMissingData, "group " + path + " is missing");
      H5O_info_t info;
      if (H5Oget_info_by_name(file_, path.c_str(), &info, lapl_) < 0 || info.type != H5O_TYPE_GROUP) {
        failRead(StatusCode::kBadShape, path + " is not a group");
      }
      return;
    }
    if (e.kind == LayoutKind::kAttribute) {
      const Hid g(H5Oopen(file_, path.c_str(), lapl_), H5Oclose);
      if (g.id < 0) failRead(StatusCode::kMissingData, "group " + path + " cannot be opened");
      if (H5Aexists(g.id, e.name.c_str()) <= 0) {
        if (e.optional) return;
        failRead(StatusCode::kMissingData, path + ":" + e.name + " is missing");
      }
      const Hid a(H5Aopen(g.id, e.name.c_str(), H5P_DEFAULT), H5Aclose);
      std::vector<hsize_t> shape;
      if (!e.scalar) {
        for (const std::string& tok : e.shape) shape.push_back(std::stoull(tok));  // attributes have numeric shapes
      }
      detail::checkAttribute(a.id, path + ":" + e.name, attrKindOf(e.dtype), e.scalar, shape, limits_);
      std::string got;
      const Hid type(H5Aget_type(a.id), H5Tclose);
      if (!detail::dtypeMatches(type.id, e.dtype, &got)) {
        failRead(StatusCode::kBadShape, path + ":" + e.name + " has dtype " + got + ", expected " + toString(e.dtype));
      }
      return;
    }
    if (!exists(path)) {
      if (e.optional) return;
      failRead(StatusCode::kMissingData, "dataset " + path + " is missing");
    }
    H5O_info_t info;
    if (H5Oget_info_by_name(file_, path.c_str(), &info, lapl_) < 0 || info.type != H5O_TYPE_DATASET) {
      failRead(StatusCode::kBadShape, path + " is not a dataset");
    }
    const Hid ds(H5Dopen2(file_, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (ds.id < 0) failRead(StatusCode::kIoError, path + " cannot be opened");
    std::string got;
    {
      const Hid type(H5Dget_type(ds.id), H5Tclose);
      if (!detail::dtypeMatches(type.id, e.dtype, &got)) {
        failRead(StatusCode::kBadShape, path + " has dtype " + got + ", expected " + toString(e.dtype));
      }
    }
    const std::vector<hsize_t> dims = detail::extentOf(ds.id, path);
    std::string want = "[";
    for (std::size_t k = 0; k < e.shape.size(); ++k) want += (k ? "," : "") + e.shape[k];
    want += "]";
    if (dims.size() != e.shape.size()) {
      failRead(StatusCode::kBadShape, path + " has shape " + dimsText(dims) + ", expected " + want);
    }
    const std::string group = path.substr(0, path.rfind('/'));
    const std::string group_path = group.empty() ? "/" : group;
    const Hid g(H5Oopen(file_, group_path.c_str(), lapl_), H5Oclose);
    for (std::size_t k = 0; k < dims.size(); ++k) {
      const std::string& tok = e.shape[k];
      long expected = -1;
      if (std::isdigit(static_cast<unsigned char>(tok[0]))) {
        expected = std::stol(tok);
      } else if (H5Aexists(g.id, tok.c_str()) > 0) {
        expected = detail::readIntAttr(g.id, group_path, tok, limits_);
      } else {
        const std::string key = group + "#" + tok;
        auto it = symbols_.find(key);
        if (it == symbols_.end()) it = symbols_.emplace(key, static_cast<long>(std::min<hsize_t>(dims[k], LONG_MAX))).first;
        expected = it->second;
      }
      if (dims[k] > static_cast<hsize_t>(LONG_MAX) || static_cast<long>(dims[k]) != expected) {
        failRead(StatusCode::kBadShape, path + " has shape " + dimsText(dims) + ", expected " + want + " with " + tok +
                                            " = " + std::to_string(expected));
      }
    }
    detail::checkStorage(ds.id, path);
  }

  hid_t file_, lapl_;
  const MapLimits& limits_;
  std::map<std::string, long> symbols_;
};

// ---------------------------------------------------------------- contents

/// Rows of a dataset the layout check has seen, bounded by `limit` before anything is sized
/// from it.
std::size_t rowsOf(hid_t file, hid_t lapl, const std::string& path, long limit, bool optional = false) {
  if (optional && H5Lexists(file, path.c_str(), lapl) <= 0) return 0;
  const Hid ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.id < 0) failRead(StatusCode::kIoError, path + " cannot be opened");
  const std::vector<hsize_t> dims = detail::extentOf(ds.id, path);
  if (dims.empty()) failRead(StatusCode::kBadShape, path + " has no rows");
  if (dims[0] > static_cast<hsize_t>(limit)) {
    failRead(StatusCode::kOutOfRange, path + " declares " + std::to_string(dims[0]) + " rows, above the limit of " +
                                          std::to_string(limit));
  }
  return static_cast<std::size_t>(dims[0]);
}

/// From 1.3 the HDF5 bytes start after the 512-byte signature block (the userblock), whose
/// tag, state and zero padding are checked whether or not a key is configured. `head`: the
/// file's first bytes (up to the block's size).
void checkUserblock(hid_t file, int minor, const std::string& head) {
  if (minor < kFirstSignableFormatMinor) return;
  const Hid fcpl(H5Fget_create_plist(file), H5Pclose);
  hsize_t userblock = 0;
  if (fcpl.id < 0 || H5Pget_userblock(fcpl.id, &userblock) < 0) failRead(StatusCode::kBadFormat, "its userblock cannot be read");
  if (userblock != kSignatureBlockBytes) {
    failRead(StatusCode::kBadFormat, "a format 1." + std::to_string(minor) + " map starts with a " +
                                         std::to_string(kSignatureBlockBytes) + "-byte signature block; this file's HDF5 "
                                         "userblock is " + std::to_string(userblock) + " bytes");
  }
  const Status s = detail::checkSignatureBlock(reinterpret_cast<const unsigned char*>(head.data()), head.size());
  if (!s.ok()) throw ReadFailure{s};
}

void readContents(hid_t file, hid_t lapl, const MapLimits& limits, const std::string& head, Map* out) {
  checkLinks(file);
  const Hid root(H5Oopen(file, "/", lapl), H5Oclose);
  if (root.id < 0) failRead(StatusCode::kBadFormat, "the root group cannot be opened");
  const std::string format = detail::readStringAttr(root.id, "/", "format", limits);
  if (format != kFormatTag) failRead(StatusCode::kBadFormat, "/:format is '" + format + "', expected 'planemap'");
  int version[2] = {0, 0};
  {
    if (H5Aexists(root.id, "format_version") <= 0) failRead(StatusCode::kMissingData, "/:format_version is missing");
    const Hid a(H5Aopen(root.id, "format_version", H5P_DEFAULT), H5Aclose);
    detail::checkAttribute(a.id, "/:format_version", detail::AttrKind::kInt, false, {2}, limits);
    if (H5Aread(a.id, H5T_NATIVE_INT, version) < 0) failRead(StatusCode::kIoError, "/:format_version cannot be read");
    if (version[0] != kFormatVersionMajor) {
      failRead(StatusCode::kUnsupportedVersion, "/:format_version is " + std::to_string(version[0]) + "." +
                                                    std::to_string(version[1]) + "; this build reads major version " +
                                                    std::to_string(kFormatVersionMajor));
    }
    if (version[1] < 0) failRead(StatusCode::kBadFormat, "/:format_version has a negative minor version");
  }
  checkUserblock(file, version[1], head);
  // From 1.2 the metadata is checksummed: HDF5's latest file format (superblock 2 or later)
  // and a content hash. A 1.0 or 1.1 file has neither and is read as before.
  const bool hashed = version[1] >= kFirstHashedFormatMinor;
  std::string stored_hash;
  if (hashed) {
    H5F_info2_t info;
    if (H5Fget_info2(file, &info) < 0) failRead(StatusCode::kBadFormat, "its superblock cannot be read");
    if (info.super.version < 2) {
      failRead(StatusCode::kBadFormat, "a format 1." + std::to_string(version[1]) +
                                           " map is written in HDF5's latest file format (superblock 2 or later, "
                                           "with checksums); this file has superblock " +
                                           std::to_string(info.super.version));
    }
    if (H5Aexists(root.id, "content_sha256") <= 0) {
      failRead(StatusCode::kMissingData, "/:content_sha256 is missing (format 1.2 and later carry a content hash)");
    }
  }
  if (H5Aexists(root.id, "content_sha256") > 0) {  // checked in any version once present
    stored_hash = detail::readStringAttr(root.id, "/", "content_sha256", limits);
    if (stored_hash.size() != 64 || stored_hash.find_first_not_of("0123456789abcdef") != std::string::npos) {
      failRead(StatusCode::kBadFormat, "/:content_sha256 is not 64 lowercase hex digits");
    }
  }
  const std::string units = detail::readStringAttr(root.id, "/", "units", limits);
  if (units != "m") failRead(StatusCode::kBadFormat, "/:units is '" + units + "'; the spec allows only 'm'");
  if (H5Lexists(file, "/planes", lapl) <= 0) failRead(StatusCode::kMissingData, "group /planes is missing");
  long count = 0;
  {
    const Hid planes(H5Oopen(file, "/planes", lapl), H5Oclose);
    if (planes.id < 0) failRead(StatusCode::kBadShape, "/planes is not a group");
    count = detail::readIntAttr(planes.id, "/planes", "count", limits);
  }
  if (count < 0 || count > limits.max_planes) {
    failRead(StatusCode::kOutOfRange, "/planes:count is " + std::to_string(count) + ", outside 0.." +
                                          std::to_string(limits.max_planes) + " (the limit of planes)");
  }

  // Every declared grid size against the limits, before the layout check opens the grids
  // (their storage checks come after) and before anything is allocated.
  std::vector<std::pair<int, int>> grid_dims;
  long total_cells = 0;
  for (long i = 0; i < count; ++i) {
    const std::string base = "/planes/" + planeGroupName(static_cast<std::size_t>(i));
    const Hid g(H5Oopen(file, base.c_str(), lapl), H5Oclose);
    if (g.id < 0) failRead(StatusCode::kMissingData, "group " + base + " is missing");
    const long rows = detail::readIntAttr(g.id, base, "rows", limits);
    const long cols = detail::readIntAttr(g.id, base, "cols", limits);
    if (rows <= 0 || cols <= 0 || rows > INT32_MAX || cols > INT32_MAX) {
      failRead(StatusCode::kBadShape, base + ": rows and cols must be in 1..2^31-1 (rows " + std::to_string(rows) +
                                          ", cols " + std::to_string(cols) + ")");
    }
    const long cells = rows * cols;  // both below 2^31: no overflow in 64 bits
    if (cells > limits.max_cells_per_plane) {
      failRead(StatusCode::kOutOfRange, base + "/esdf: rows x cols = " + std::to_string(rows) + " x " + std::to_string(cols) +
                                            " cells, above the limit of " + std::to_string(limits.max_cells_per_plane) +
                                            " per plane");
    }
    total_cells += cells;
    if (total_cells > limits.max_total_cells) {
      failRead(StatusCode::kOutOfRange, base + "/esdf: the planes up to here declare " + std::to_string(total_cells) +
                                            " cells, above the limit of " + std::to_string(limits.max_total_cells) + " in all");
    }
    grid_dims.emplace_back(static_cast<int>(rows), static_cast<int>(cols));
  }
  LayoutChecker(file, lapl, limits).check(static_cast<std::size_t>(count));
  std::vector<std::size_t> polygon_rows;
  for (long i = 0; i < count; ++i) {
    const std::string base = "/planes/" + planeGroupName(static_cast<std::size_t>(i));
    polygon_rows.push_back(rowsOf(file, lapl, base + "/polygon", limits.max_polygon_vertices));
  }
  const std::size_t nc = rowsOf(file, lapl, "/connections/planes", limits.max_connections);
  const std::size_t nv = rowsOf(file, lapl, "/graph/vertex_positions", limits.max_vertices);
  const std::size_t ne = rowsOf(file, lapl, "/graph/edge_plane", limits.max_edges);

  Map map;
  map.meta.frame_id = detail::readStringAttr(root.id, "/", "frame_id", limits);
  map.meta.compiler_version = detail::readStringAttr(root.id, "/", "compiler_version", limits);
  map.meta.config_yaml = detail::readStringAttr(root.id, "/", "config_yaml", limits);
  if (H5Aexists(root.id, "up") > 0) {  // format 1.1; the layout check has seen its dtype and shape
    const Hid a(H5Aopen(root.id, "up", H5P_DEFAULT), H5Aclose);
    if (H5Aread(a.id, H5T_NATIVE_DOUBLE, map.meta.up.data()) < 0) failRead(StatusCode::kIoError, "/:up cannot be read");
  }
  {
    std::istringstream shas(detail::readStringAttr(root.id, "/", "input_sha256", limits));
    std::string line;
    while (std::getline(shas, line)) if (!line.empty()) map.meta.input_sha256.push_back(line);
  }
  const detail::DatasetReader read{file};
  for (long i = 0; i < count; ++i) {
    const std::string base = "/planes/" + planeGroupName(static_cast<std::size_t>(i));
    const Hid g(H5Oopen(file, base.c_str(), lapl), H5Oclose);
    Plane p;
    p.id = static_cast<int>(detail::readIntAttr(g.id, base, "id", limits));
    const std::string kind = detail::readStringAttr(g.id, base, "kind", limits);
    if (!parsePlaneKind(kind, &p.kind)) failRead(StatusCode::kOutOfRange, base + ":kind is '" + kind + "' (floor|ramp|stair)");
    p.inclination_rad = detail::readDoubleAttr(g.id, base, "inclination_rad", limits);
    p.grid.resolution_m = detail::readDoubleAttr(g.id, base, "resolution_m", limits);
    p.grid.rows = grid_dims[static_cast<std::size_t>(i)].first;
    p.grid.cols = grid_dims[static_cast<std::size_t>(i)].second;
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> T;
    read(base + "/world_from_plane", H5T_NATIVE_DOUBLE, T.data(), 16);
    p.world_from_plane.matrix() = T;
    const std::size_t np = polygon_rows[static_cast<std::size_t>(i)];
    std::vector<double> poly(2 * np);
    read(base + "/polygon", H5T_NATIVE_DOUBLE, poly.data(), poly.size());
    for (std::size_t k = 0; k < np; ++k) p.polygon.emplace_back(poly[2 * k], poly[2 * k + 1]);
    read(base + "/grid_origin", H5T_NATIVE_DOUBLE, p.grid.origin_m.data(), 2);
    p.grid.states.resize(p.grid.size());
    p.grid.esdf_m.resize(p.grid.size());
    read(base + "/states", H5T_NATIVE_UINT8, p.grid.states.data(), p.grid.size());
    read(base + "/esdf", H5T_NATIVE_FLOAT, p.grid.esdf_m.data(), p.grid.size());
    map.planes.push_back(std::move(p));
  }
  std::vector<int> pairs(2 * nc);
  std::vector<double> ends(6 * nc);
  read("/connections/planes", H5T_NATIVE_INT, pairs.data(), pairs.size());
  read("/connections/endpoints", H5T_NATIVE_DOUBLE, ends.data(), ends.size());
  // Format 1.1 says why a line has no vertex; a 1.0 file's lines are joined if one lies on them.
  std::vector<std::uint8_t> status(nc, static_cast<std::uint8_t>(JoinStatus::kJoined));
  if (H5Lexists(file, "/connections/status", lapl) > 0) {
    read("/connections/status", H5T_NATIVE_UINT8, status.data(), status.size());
  }
  for (std::size_t i = 0; i < nc; ++i) {
    Connection c;
    c.plane_a = pairs[2 * i];
    c.plane_b = pairs[2 * i + 1];
    c.endpoint0 = Vec3(ends[6 * i], ends[6 * i + 1], ends[6 * i + 2]);
    c.endpoint1 = Vec3(ends[6 * i + 3], ends[6 * i + 4], ends[6 * i + 5]);
    c.status = static_cast<JoinStatus>(status[i]);
    map.connections.push_back(c);
  }
  std::vector<double> vpos(3 * nv);
  std::vector<int> vconn(nv);
  read("/graph/vertex_positions", H5T_NATIVE_DOUBLE, vpos.data(), vpos.size());
  read("/graph/vertex_connection", H5T_NATIVE_INT, vconn.data(), vconn.size());
  for (std::size_t i = 0; i < nv; ++i) {
    map.vertices.push_back(GraphVertex{vconn[i], Vec3(vpos[3 * i], vpos[3 * i + 1], vpos[3 * i + 2])});
  }
  std::vector<int> evert(2 * ne), eplane(ne);
  std::vector<double> ecost(ne);
  read("/graph/edge_vertices", H5T_NATIVE_INT, evert.data(), evert.size());
  read("/graph/edge_plane", H5T_NATIVE_INT, eplane.data(), eplane.size());
  read("/graph/edge_cost", H5T_NATIVE_DOUBLE, ecost.data(), ecost.size());
  for (std::size_t i = 0; i < ne; ++i) map.edges.push_back(GraphEdge{evert[2 * i], evert[2 * i + 1], eplane[i], ecost[i]});

  // The content hash and the rules: a changed value may break a rule (that message says
  // which, and that the hash does not match either) or keep them all (then the hash alone).
  const bool changed = !stored_hash.empty() && mapContentSha256(map, version[0], version[1]) != stored_hash;
  const Status valid = validateMap(map, limits);
  if (!valid.ok()) {
    if (!changed) throw ReadFailure{valid};
    throw ReadFailure{Status(valid.code(), valid.message() + "; the content hash does not match either (the file "
                                                             "changed after it was written)")};
  }
  if (changed) {
    failRead(StatusCode::kChecksumFailed, "the contents do not match /:content_sha256 (the file was corrupted or "
                                          "edited after it was written)");
  }
  *out = std::move(map);
}

/// Opens `file` (made by `open`) and reads it, every failure a Status naming `path`.
template <class Open>
Status readOpened(const std::string& path, const Open& open, const MapLimits& limits, const std::string& head, Map* map) {
  try {
    const Hid fapl(detail::makeFileAccess(), H5Pclose);
    const Hid lapl(detail::makeLinkAccess(), H5Pclose);
    const Hid file(open(fapl.id), H5Fclose);
    if (file.id < 0) return Status(StatusCode::kBadFormat, path + ": HDF5 file cannot be opened (truncated or corrupted)");
    readContents(file.id, lapl.id, limits, head, map);
  } catch (const ReadFailure& f) {
    return Status(f.status.code(), path + ": " + f.status.message());
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::kInternal, path + ": out of memory while reading (the limits of MapLimits let too much through)");
  } catch (const std::exception& e) {
    return Status(StatusCode::kInternal, path + ": " + e.what());
  } catch (...) {
    return Status(StatusCode::kInternal, path + ": unknown failure while reading");
  }
  return Status::Ok();
}

/// The first bytes of a file, up to the signature block's size (fewer when it is shorter).
std::string readHead(const std::string& path) {
  std::string head(kSignatureBlockBytes, '\0');
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return {};
  head.resize(std::fread(head.data(), 1, head.size(), f));
  std::fclose(f);
  return head;
}

}  // namespace

namespace detail {

Status readMapBytes(const std::string& path, const std::string& bytes, Map* map, const MapLimits& limits) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const auto open = [&](hid_t fapl) -> hid_t {
    // HDF5's in-memory driver over a copy of the bytes: nothing is read from the file again.
    if (H5Pset_fapl_core(fapl, 1 << 20, 0) < 0 ||
        H5Pset_file_image(fapl, const_cast<char*>(bytes.data()), bytes.size()) < 0) {
      return -1;
    }
    // The core driver refuses an image whose name opens on disk: name it inside the map,
    // as if the map were a folder, which no file system lets open.
    return H5Fopen((path + "/(in memory)").c_str(), H5F_ACC_RDONLY, fapl);
  };
  return readOpened(path, open, limits, bytes.substr(0, std::min(bytes.size(), kSignatureBlockBytes)), map);
}

}  // namespace detail

Status readMap(const std::string& path, Map* map, const MapLimits& limits) {
  MapReadOptions options;
  options.limits = limits;
  return readMap(path, map, options);
}

Status readMap(const std::string& path, Map* map, const MapReadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status(StatusCode::kNotFound, path + ": no such file");
  if (!fs::is_regular_file(path, ec)) return Status(StatusCode::kIoError, path + ": not a regular file");
  if (options.trusted_key) {
    // The signature first, over the bytes then parsed: no byte is read twice.
    std::string bytes;
    Status s = detail::readWholeFile(path, options.limits.max_file_bytes, "MapLimits::max_file_bytes", &bytes);
    if (!s.ok()) return s;
    s = detail::verifyMapSignature(path, bytes, *options.trusted_key);
    if (!s.ok()) return s;
    return detail::readMapBytes(path, bytes, map, options.limits);
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) return Status(StatusCode::kBadFormat, path + ": not an HDF5 file");
  const auto open = [&](hid_t fapl) { return H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl); };
  return readOpened(path, open, options.limits, readHead(path), map);
}

}  // namespace planemap
