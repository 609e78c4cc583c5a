#pragma once
// Compares a compiled map with its scene's ground truth, criterion by criterion (issue 3's
// "must hold" list). Used by the compiler's scene tests and the benchmark.
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "scene.hpp"

namespace planemap::testing {

struct TruthComparison {
  std::vector<std::string> failures;  ///< one line per violated criterion
  std::vector<int> match;             ///< truth plane -> map plane, or -1
  std::string report;                 ///< a readable table of what was matched
};

/// Issue 3's criteria, every one a failure when not met.
TruthComparison compareToTruth(const scenes::Scene& scene, const scenes::GroundTruth& truth, const Map& map);

}  // namespace planemap::testing
