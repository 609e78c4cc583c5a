// libFuzzer target: readMap on arbitrary bytes. Every input must come back as a Status (ok or
// a refusal): no crash, no sanitizer report, no hang, no exception. The bytes go to a file
// (readMap takes a path) in $PLANEMAP_FUZZ_DIR (default /tmp), one per process.
#include <hdf5.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "planemap/common/map_io.hpp"

namespace {

std::string scratchPath() {
  const char* dir = std::getenv("PLANEMAP_FUZZ_DIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/planemap-fuzz-" + std::to_string(::getpid()) + ".pmap";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratchPath();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  // Limits below the defaults keep one input's memory under libFuzzer's 2 GB RSS limit (a
  // 2e8-cell map is 1 GB of grids, legitimately); every check is the same.
  planemap::MapLimits limits;
  limits.max_total_cells = 20000000;
  limits.max_cells_per_plane = 10000000;
  planemap::Map map;
  const planemap::Status s = planemap::readMap(path, &map, limits);
  if (s.ok() && !planemap::validateMap(map, limits).ok()) std::abort();  // ok means valid
  // The reader closes every file, group, dataset and attribute it opened, on every path
  // (transient datatypes are not counted: HDF5's C++ API keeps its predefined ones open).
  // Leaks inside HDF5 itself on corrupted metadata are suppressed in fuzz/lsan.supp.
  const unsigned kinds = H5F_OBJ_FILE | H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_ATTR;
  const ssize_t open = H5Fget_obj_count(static_cast<hid_t>(H5F_OBJ_ALL), kinds);
  if (open != 0) {
    std::fprintf(stderr, "fuzz_map_loader: %zd HDF5 objects left open\n", open);
    std::abort();
  }
  return 0;
}
