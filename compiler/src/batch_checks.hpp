#pragma once
// The checks a batch manifest names for a map, e.g. "storey 0 reaches storey 3". A storey is
// a level of the building: the floors of 20 m^2 Safe or more (the floors `planemapc diff`
// pairs, common/map_diff.hpp), grouped while each lies within 0.5 m above the one below it,
// counted from 0, the lowest. Reach is through the map's plane graph (common/map_explain.hpp).
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"

namespace planemap::compiler {

struct StoreyConfig {
  double min_floor_area_m2 = 20.0;  ///< a floor of at least this Safe area belongs to a storey [m^2]
  double same_storey_m = 0.5;       ///< a floor this close above the one below it is on its storey [m]
};

struct BatchStorey {
  double height_m = 0.0;    ///< the height along up of its largest floor [m]
  std::vector<int> planes;  ///< its floors (indices into map.planes), lowest first
};

/// The map's storeys, lowest first.
std::vector<BatchStorey> batchStoreys(const Map& map, const StoreyConfig& config = {});

/// "storey A reaches storey B" or "storey A does not reach storey B" (A, B from 0, the lowest).
struct StoreyCheck {
  int from = 0, to = 0;
  bool reaches = true;  ///< false: the check wants the two apart
};

/// Parses one check; the message lists the forms it takes.
Status parseStoreyCheck(const std::string& text, StoreyCheck* check);

struct CheckOutcome {
  bool passed = false;
  std::string message;  ///< one line: what was found, e.g. "storey 0 (at 0.00 m) reaches storey 3 (at 9.00 m): plane 2 to plane 7"
};

/// Evaluates a parsed check on a map whose storeys are `storeys` (batchStoreys): storey A
/// reaches storey B when the graph joins some floor of A to some floor of B.
CheckOutcome evaluateStoreyCheck(const StoreyCheck& check, const Map& map, const std::vector<BatchStorey>& storeys);

}  // namespace planemap::compiler
