#pragma once
// planemapc explain MAP --from x,y,z --to x,y,z [--json]
#include <string>

#include "planemap/common/status.hpp"

namespace planemap::compiler {

/// Explains why the places at `from` and `to` (x,y,z) are or are not joined in the map: the
/// text (or JSON) to print and whether they are joined, or a status naming what is wrong with
/// the arguments or the map.
Status explainCommand(const std::string& map_path, const std::string& from, const std::string& to, bool json,
                      std::string* output, bool* joined = nullptr);

}  // namespace planemap::compiler
