#pragma once
// Private to planemap::common's map reader: checked HDF5 access. Every function here checks
// what it is about to touch (type class, string kind, dataspace, layout, filters, storage)
// before it reads, and throws ReadFailure (caught at readMap's edge) on anything else.
#include <hdf5.h>

#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/map_layout.hpp"
#include "planemap/common/status.hpp"

namespace planemap::detail {

/// Thrown inside the reader only; converted to a Status at readMap's edge.
struct ReadFailure {
  Status status;
};

[[noreturn]] void failRead(StatusCode code, const std::string& message);

/// An HDF5 identifier closed with its own close function when it goes out of scope.
struct Hid {
  Hid(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() {
    if (id >= 0) close(id);
  }
  hid_t id;
  herr_t (*close)(hid_t);
};

/// File access with the default driver and no external-file caching.
hid_t makeFileAccess();
/// Link access that refuses to traverse any external link (a second defence after the scan
/// of every link): used for every object the reader opens by path.
hid_t makeLinkAccess();

enum class AttrKind { kString, kInt, kFloat };

/// Checks an attribute before it is read: its type class, for strings a fixed length of at
/// most limits.max_string_bytes (a variable-length string is refused), and its dataspace:
/// scalar (or one element) when `scalar`, else simple with exactly the extent `shape`.
void checkAttribute(hid_t attr, const std::string& what, AttrKind kind, bool scalar, const std::vector<hsize_t>& shape,
                    const MapLimits& limits);

long readIntAttr(hid_t obj, const std::string& where, const std::string& name, const MapLimits& limits);
double readDoubleAttr(hid_t obj, const std::string& where, const std::string& name, const MapLimits& limits);
std::string readStringAttr(hid_t obj, const std::string& where, const std::string& name, const MapLimits& limits);

/// True if the type is `want`; `got` says what it is ("int32", "string", "class 6", ...).
bool dtypeMatches(hid_t type, LayoutDtype want, std::string* got);

/// The extent of a dataset with a simple (or scalar: empty) dataspace; refuses a null one.
std::vector<hsize_t> extentOf(hid_t dataset, const std::string& path);

/// Refuses virtual datasets, external raw storage, filters other than shuffle, deflate and
/// Fletcher32, unwritten (unallocated or partly allocated) storage and storage too small to
/// hold the declared extent.
void checkStorage(hid_t dataset, const std::string& path);

/// Reads a whole dataset the layout check has passed, telling a checksum failure apart from
/// other read errors; checks its element count is `elements` first.
struct DatasetReader {
  hid_t file;
  void operator()(const std::string& path, hid_t mem_type, void* buffer, std::size_t elements) const;
};

}  // namespace planemap::detail
