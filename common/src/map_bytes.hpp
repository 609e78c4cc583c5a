#pragma once
// Whole-file helpers of the map I/O, private to planemap::common: reading a file into memory
// (map_bytes.cpp; replacing one is planemap/common/file_write.hpp), and reading a map from bytes
// already in memory (map_read.cpp), so that the bytes whose signature was checked are the bytes
// parsed.
#include <string>
#include <sys/types.h>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"

namespace planemap::detail {

/// The whole of `path` into `bytes`; refuses a file above `max_bytes`, naming `limit` (the
/// setting that raises it) in the message.
Status readWholeFile(const std::string& path, long max_bytes, const char* limit, std::string* bytes);

/// readMap on a file image: `bytes` are the file's, `path` names it in messages.
Status readMapBytes(const std::string& path, const std::string& bytes, Map* map, const MapLimits& limits);

}  // namespace planemap::detail
