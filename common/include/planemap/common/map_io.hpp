#pragma once
// Reading, writing and validating .pmap files (HDF5). The only header of planemap whose
// implementation knows HDF5; it exposes none of it.
#include <string>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"

namespace planemap {

struct MapWriteConfig {
  int deflate_level = 6;   ///< zlib level 0..9 for every dataset
  bool checksums = true;   ///< Fletcher32 per chunk (readers verify it)
};

/// Writes `map` to `path` atomically: a temporary file in the same folder, then a rename.
/// Refuses a map that fails validateMap(). Never leaves a partial file behind.
Status writeMap(const Map& map, const std::string& path, const MapWriteConfig& config = {});

/// Reads and fully validates a map file, trusting nothing in it: every link a hard link
/// inside the file (no external or soft links); every attribute's type class, string kind
/// (fixed length only) and dataspace checked before it is read; the format tag, major version
/// and units; every declared size against `limits` and every dataset's dtype, shape, layout
/// (no virtual datasets, no external storage), filters and written storage before anything
/// is allocated; checksums; then validateMap(). Never throws: on failure `map` is untouched
/// and the message names the file, the dataset or attribute and the rule.
Status readMap(const std::string& path, Map* map, const MapLimits& limits = {});

/// Convenience for API edges: throws planemap::Error on failure.
Map loadMapOrThrow(const std::string& path);

/// Bytes used by each top-level group ("planes", "connections", "graph") and "total"
/// (the file size), as stored (after compression).
struct MapFileSizes {
  std::size_t planes = 0, connections = 0, graph = 0, total = 0;
};
Status mapFileSizes(const std::string& path, MapFileSizes* sizes);

}  // namespace planemap
