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

/// Reads and fully validates a map file: format tag, major version, layout (every group,
/// dataset and attribute with its dtype and shape), checksums, index ranges, finiteness.
/// On failure `map` is untouched and the message names the file and the dataset.
Status readMap(const std::string& path, Map* map);

/// Convenience for API edges: throws planemap::Error on failure.
Map loadMapOrThrow(const std::string& path);

/// Bytes used by each top-level group ("planes", "connections", "graph") and "total"
/// (the file size), as stored (after compression).
struct MapFileSizes {
  std::size_t planes = 0, connections = 0, graph = 0, total = 0;
};
Status mapFileSizes(const std::string& path, MapFileSizes* sizes);

}  // namespace planemap
