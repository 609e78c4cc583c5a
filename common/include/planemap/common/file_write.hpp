#pragma once
// Replacing a file whole: a reader (or a crash) never sees a half-written one.
#include <string>
#include <sys/types.h>

#include "planemap/common/status.hpp"

namespace planemap {

/// Writes `bytes` to `path` through a temporary file beside it (`<path>.tmp<PID>`), fsync and
/// rename, with permissions exactly `mode`; on any failure the temporary file is removed and
/// `path` is as it was. `overwrite` false: refuses when `path` exists (the new file is then
/// linked into place, which fails rather than replaces).
Status writeFileAtomically(const std::string& path, const std::string& bytes, mode_t mode = 0644, bool overwrite = true);

}  // namespace planemap
