#pragma once
// planemapc diff OLD.pmap NEW.pmap [--json]
#include <string>

#include "planemap/common/status.hpp"

namespace planemap::compiler {

/// Compares two maps of one building (common/map_diff.hpp): the text (or JSON) to print and
/// how many pairs of storeys the old map joined and the new one does not, or a status naming
/// the map that could not be read.
Status diffCommand(const std::string& old_path, const std::string& new_path, bool json, std::string* output,
                   int* reach_lost = nullptr);

}  // namespace planemap::compiler
