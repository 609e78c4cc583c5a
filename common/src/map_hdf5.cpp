// Checked HDF5 access for the map reader (see map_hdf5.hpp).
#include "map_hdf5.hpp"

#include <algorithm>
#include <sstream>

namespace planemap::detail {
namespace {

std::string shapeText(const std::vector<hsize_t>& d) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < d.size(); ++i) s << (i ? "," : "") << d[i];
  s << "]";
  return s.str();
}

/// A dataset the writer makes has at most a few hundred chunks (about 2^18 values each).
constexpr long kMaxChunksPerDataset = 65536;

std::string dimsOf(const std::vector<hsize_t>& d) { return shapeText(d); }

herr_t denyExternalLink(const char*, const char*, const char*, const char*, unsigned*, hid_t, void*) { return -1; }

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

hid_t openAttribute(hid_t obj, const std::string& where, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) failRead(StatusCode::kMissingData, where + ":" + name + " is missing");
  const hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  if (a < 0) failRead(StatusCode::kIoError, where + ":" + name + " cannot be opened");
  return a;
}

}  // namespace

void failRead(StatusCode code, const std::string& message) { throw ReadFailure{Status(code, message)}; }

hid_t makeFileAccess() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);  // closing the file closes every object left open in it
  H5Pset_elink_file_cache_size(fapl, 0);
  return fapl;
}

hid_t makeLinkAccess() {
  const hid_t lapl = H5Pcreate(H5P_LINK_ACCESS);
  H5Pset_elink_cb(lapl, denyExternalLink, nullptr);
  H5Pset_nlinks(lapl, 1);  // no chain of soft links to follow
  return lapl;
}

void checkAttribute(hid_t attr, const std::string& what, AttrKind kind, bool scalar, const std::vector<hsize_t>& shape,
                    const MapLimits& limits) {
  if (attr < 0) failRead(StatusCode::kIoError, what + " cannot be opened");
  const Hid type(H5Aget_type(attr), H5Tclose);
  if (type.id < 0) failRead(StatusCode::kBadFormat, what + ": its type cannot be read");
  const H5T_class_t cls = H5Tget_class(type.id);
  const std::size_t size = H5Tget_size(type.id);
  switch (kind) {
    case AttrKind::kString:
      if (cls != H5T_STRING) failRead(StatusCode::kBadShape, what + " is not a string");
      if (H5Tis_variable_str(type.id) != 0) {
        failRead(StatusCode::kBadShape, what + " is a variable-length string; the spec stores fixed-length strings");
      }
      if (size == 0 || size > static_cast<std::size_t>(limits.max_string_bytes)) {
        failRead(StatusCode::kOutOfRange, what + " is a string of " + std::to_string(size) + " bytes, outside 1.." +
                                              std::to_string(limits.max_string_bytes));
      }
      break;
    case AttrKind::kInt:
      if (cls != H5T_INTEGER || size > 8) failRead(StatusCode::kBadShape, what + " is not an integer");
      break;
    case AttrKind::kFloat:
      if (cls != H5T_FLOAT || (size != 4 && size != 8)) failRead(StatusCode::kBadShape, what + " is not a float32 or float64");
      break;
  }
  const Hid space(H5Aget_space(attr), H5Sclose);
  if (space.id < 0) failRead(StatusCode::kBadFormat, what + ": its dataspace cannot be read");
  const H5S_class_t sc = H5Sget_simple_extent_type(space.id);
  if (scalar) {
    if (sc != H5S_SCALAR) {
      failRead(StatusCode::kBadShape, what + " is not a scalar (a dataspace of " +
                                          std::to_string(H5Sget_simple_extent_npoints(space.id)) + " elements)");
    }
    return;
  }
  std::vector<hsize_t> dims;
  if (sc == H5S_SIMPLE) {
    const int rank = H5Sget_simple_extent_ndims(space.id);
    if (rank > 0 && rank <= H5S_MAX_RANK) {
      dims.resize(static_cast<std::size_t>(rank));
      H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
    }
  }
  if (sc != H5S_SIMPLE || dims != shape) {
    failRead(StatusCode::kBadShape, what + " has shape " + (sc == H5S_SIMPLE ? shapeText(dims) : "scalar or null") +
                                        ", expected " + shapeText(shape));
  }
}

long readIntAttr(hid_t obj, const std::string& where, const std::string& name, const MapLimits& limits) {
  const Hid a(openAttribute(obj, where, name), H5Aclose);
  checkAttribute(a.id, where + ":" + name, AttrKind::kInt, true, {}, limits);
  long v = 0;
  if (H5Aread(a.id, H5T_NATIVE_LONG, &v) < 0) failRead(StatusCode::kIoError, where + ":" + name + " cannot be read");
  return v;
}

double readDoubleAttr(hid_t obj, const std::string& where, const std::string& name, const MapLimits& limits) {
  const Hid a(openAttribute(obj, where, name), H5Aclose);
  checkAttribute(a.id, where + ":" + name, AttrKind::kFloat, true, {}, limits);
  double v = 0;
  if (H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) < 0) failRead(StatusCode::kIoError, where + ":" + name + " cannot be read");
  return v;
}

std::string readStringAttr(hid_t obj, const std::string& where, const std::string& name, const MapLimits& limits) {
  const Hid a(openAttribute(obj, where, name), H5Aclose);
  checkAttribute(a.id, where + ":" + name, AttrKind::kString, true, {}, limits);
  // A fixed-length scalar string: exactly H5Tget_size bytes, read with its own type.
  const Hid type(H5Aget_type(a.id), H5Tclose);
  std::string buf(H5Tget_size(type.id), '\0');
  if (H5Aread(a.id, type.id, buf.data()) < 0) failRead(StatusCode::kIoError, where + ":" + name + " cannot be read");
  const auto nul = buf.find('\0');
  if (nul != std::string::npos) buf.resize(nul);
  return buf;
}

bool dtypeMatches(hid_t type, LayoutDtype want, std::string* got) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (cls == H5T_STRING) *got = "string";
  else if (cls == H5T_INTEGER) *got = (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * size);
  else if (cls == H5T_FLOAT) *got = "float" + std::to_string(8 * size);
  else *got = "class " + std::to_string(static_cast<int>(cls));
  return *got == toString(want);
}

std::vector<hsize_t> extentOf(hid_t dataset, const std::string& path) {
  const Hid space(H5Dget_space(dataset), H5Sclose);
  if (space.id < 0) failRead(StatusCode::kBadFormat, path + ": its dataspace cannot be read");
  const H5S_class_t sc = H5Sget_simple_extent_type(space.id);
  if (sc == H5S_SCALAR) return {};
  if (sc != H5S_SIMPLE) failRead(StatusCode::kBadShape, path + " has a null dataspace");
  const int rank = H5Sget_simple_extent_ndims(space.id);
  if (rank <= 0 || rank > H5S_MAX_RANK) failRead(StatusCode::kBadShape, path + " has rank " + std::to_string(rank));
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return dims;
}

void checkStorage(hid_t dataset, const std::string& path) {
  const Hid dcpl(H5Dget_create_plist(dataset), H5Pclose);
  if (dcpl.id < 0) failRead(StatusCode::kBadFormat, path + ": its creation properties cannot be read");
  const H5D_layout_t layout = H5Pget_layout(dcpl.id);
  if (layout == H5D_VIRTUAL) {
    failRead(StatusCode::kBadFormat, path + " is a virtual dataset (its data would come from other datasets or files)");
  }
  if (layout != H5D_COMPACT && layout != H5D_CONTIGUOUS && layout != H5D_CHUNKED) {
    failRead(StatusCode::kBadFormat, path + " has an unknown storage layout");
  }
  const int external = H5Pget_external_count(dcpl.id);
  if (external != 0) {
    failRead(StatusCode::kBadFormat, path + " stores its data in " + std::to_string(external) +
                                         " external file(s); a map holds its data itself");
  }
  const int filters = H5Pget_nfilters(dcpl.id);
  if (filters < 0) failRead(StatusCode::kBadFormat, path + ": its filters cannot be read");
  bool deflate = false, fletcher = false;
  int last = -1;  // the writer's pipeline: shuffle, deflate, Fletcher32, each at most once, in that order
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0, config = 0;
    std::size_t cd_count = 0;
    const H5Z_filter_t f = H5Pget_filter2(dcpl.id, static_cast<unsigned>(i), &flags, &cd_count, nullptr, 0, nullptr, &config);
    int rank = -1;
    if (f == H5Z_FILTER_SHUFFLE) rank = 0;
    else if (f == H5Z_FILTER_DEFLATE) rank = 1, deflate = true;
    else if (f == H5Z_FILTER_FLETCHER32) rank = 2, fletcher = true;
    else {
      failRead(StatusCode::kBadFormat, path + " uses filter " + std::to_string(f) +
                                           "; a map uses only shuffle, deflate and Fletcher32 (no filter plugins)");
    }
    // A second Fletcher32 after deflate would checksum the inflated bytes, which HDF5 1.10
    // does past its buffer when they are fewer than 4 (a one-bit flip in a 1.1 map's filter
    // message turned shuffle into Fletcher32: a segfault).
    if (rank <= last) {
      failRead(StatusCode::kBadFormat, path + ": filter " + std::to_string(f) + " is out of order or repeated; a map's "
                                           "pipeline is shuffle, deflate, Fletcher32, each at most once, in that order");
    }
    last = rank;
  }
  const Hid space(H5Dget_space(dataset), H5Sclose);
  const hssize_t elements = H5Sget_simple_extent_npoints(space.id);
  if (elements < 0) failRead(StatusCode::kBadFormat, path + ": its extent cannot be read");
  if (elements == 0) return;
  // Every chunk present (H5Dget_space_status compares bytes, so compressed chunks always look
  // "partly allocated": count the chunks instead); contiguous and compact storage allocated.
  bool none = false, part = false;
  if (layout == H5D_CHUNKED) {
    const int rank = H5Sget_simple_extent_ndims(space.id);
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0))), chunk(dims.size());
    H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
    if (rank <= 0 || H5Pget_chunk(dcpl.id, rank, chunk.data()) != rank) {
      failRead(StatusCode::kBadFormat, path + ": its chunk shape cannot be read");
    }
    std::vector<hsize_t> per_dim(dims.size());
    double expected = 1.0;
    for (std::size_t k = 0; k < dims.size(); ++k) {
      if (chunk[k] == 0 || chunk[k] > dims[k]) {  // the writer's chunks never exceed the extent
        failRead(StatusCode::kBadShape, path + " has chunks of " + shapeText(chunk) + " for an extent of " + shapeText(dims));
      }
      per_dim[k] = (dims[k] + chunk[k] - 1) / chunk[k];
      expected *= static_cast<double>(per_dim[k]);
    }
    if (expected > static_cast<double>(kMaxChunksPerDataset)) {
      failRead(StatusCode::kBadShape, path + " is cut into " + std::to_string(static_cast<long long>(expected)) +
                                          " chunks, above the limit of " + std::to_string(kMaxChunksPerDataset));
    }
    // Every chunk, looked up by its coordinates: present, inside the file, stored with every
    // filter, and long enough for its Fletcher32 checksum (HDF5 1.10 reads past its buffer
    // on a shorter one: found by fuzz_map_loader).
    const Hid file(H5Iget_file_id(dataset), H5Fclose);
    hsize_t file_bytes = 0;
    if (file.id < 0 || H5Fget_filesize(file.id, &file_bytes) < 0) failRead(StatusCode::kIoError, path + ": file size unknown");
    std::vector<hsize_t> index(dims.size(), 0), offset(dims.size());
    long missing = 0;
    for (long n = 0; n < static_cast<long>(expected); ++n) {
      for (std::size_t k = 0; k < dims.size(); ++k) offset[k] = index[k] * chunk[k];
      unsigned mask = 0;
      haddr_t addr = HADDR_UNDEF;
      hsize_t bytes = 0;
      if (H5Dget_chunk_info_by_coord(dataset, offset.data(), &mask, &addr, &bytes) < 0) {
        failRead(StatusCode::kBadFormat, path + ": its chunk index cannot be read");
      }
      if (addr == HADDR_UNDEF) {
        ++missing;
      } else if (mask != 0 || bytes < (fletcher ? 5u : 1u) || addr > file_bytes || bytes > file_bytes - addr) {
        failRead(StatusCode::kBadShape, path + ": the chunk at " + dimsOf(offset) + " is " + std::to_string(bytes) +
                                            " bytes at " + std::to_string(addr) + (mask != 0 ? ", its filters skipped" : "") +
                                            ": not a chunk this file can hold");
      }
      for (std::size_t k = dims.size(); k-- > 0;) {  // the next chunk coordinate, last dimension fastest
        if (++index[k] < per_dim[k]) break;
        index[k] = 0;
      }
    }
    none = missing == static_cast<long>(expected);
    part = !none && missing > 0;
  } else {
    H5D_space_status_t status = H5D_SPACE_STATUS_ERROR;
    if (H5Dget_space_status(dataset, &status) < 0) status = H5D_SPACE_STATUS_NOT_ALLOCATED;
    none = status == H5D_SPACE_STATUS_NOT_ALLOCATED;
    part = status == H5D_SPACE_STATUS_PART_ALLOCATED;
  }
  if (none || part) {
    failRead(StatusCode::kBadShape, path + ": " + (part ? "part of its storage" : "its storage") +
                                        " was never written (it would read back as fill values)");
  }
  const Hid type(H5Dget_type(dataset), H5Tclose);
  const double raw = static_cast<double>(elements) * static_cast<double>(H5Tget_size(type.id));
  // zlib cannot compress better than about 1032:1; without deflate the bytes are all there.
  const double max_ratio = deflate ? 1100.0 : 1.0;
  const double stored = static_cast<double>(H5Dget_storage_size(dataset));
  if (stored * max_ratio < raw) {
    failRead(StatusCode::kBadShape, path + ": " + std::to_string(static_cast<long long>(stored)) +
                                        " stored bytes cannot hold its declared " +
                                        std::to_string(static_cast<long long>(raw)) + " bytes");
  }
}

void DatasetReader::operator()(const std::string& path, hid_t mem_type, void* buffer, std::size_t elements) const {
  if (elements == 0) return;
  const Hid dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
  H5Pset_elink_cb(dapl.id, denyExternalLink, nullptr);
  const Hid ds(H5Dopen2(file, path.c_str(), dapl.id), H5Dclose);
  if (ds.id < 0) failRead(StatusCode::kIoError, path + " cannot be opened");
  const Hid space(H5Dget_space(ds.id), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.id) != static_cast<hssize_t>(elements)) {
    failRead(StatusCode::kBadShape, path + " does not hold the " + std::to_string(elements) + " values it should");
  }
  if (H5Dread(ds.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer) < 0) {
    if (errorStackHasChecksumFailure()) {
      failRead(StatusCode::kChecksumFailed, path + ": Fletcher32 checksum does not match (corrupted data)");
    }
    failRead(StatusCode::kIoError, path + ": cannot be read (truncated or corrupted file)");
  }
}

}  // namespace planemap::detail
