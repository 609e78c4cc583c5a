#pragma once
// Whole-file helpers of the map I/O, private to planemap::common: reading a file into memory
// and replacing one atomically (map_bytes.cpp), and reading a map from bytes already in memory
// (map_read.cpp), so that the bytes whose signature was checked are the bytes parsed.
#include <string>
#include <sys/types.h>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"

namespace planemap::detail {

/// The whole of `path` into `bytes`; refuses a file above `max_bytes`, naming `limit` (the
/// setting that raises it) in the message.
Status readWholeFile(const std::string& path, long max_bytes, const char* limit, std::string* bytes);

/// Writes `bytes` to `path` through a temporary file beside it (`<path>.tmp<PID>`), fsync and
/// rename, with permissions `mode`. `overwrite` false: refuses when `path` exists (the new
/// file is then linked into place, which fails rather than replaces).
Status writeFileAtomically(const std::string& path, const std::string& bytes, mode_t mode, bool overwrite);

/// readMap on a file image: `bytes` are the file's, `path` names it in messages.
Status readMapBytes(const std::string& path, const std::string& bytes, Map* map, const MapLimits& limits);

}  // namespace planemap::detail
