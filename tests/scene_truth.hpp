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

/// `skip_stairs`: leave stair planes, their connections and graph links out of the criteria
/// (reported, not failed) — for the scenes whose stairs docs/compiler-results.md lists as not
/// yet found.
TruthComparison compareToTruth(const scenes::Scene& scene, const scenes::GroundTruth& truth, const Map& map,
                               bool skip_stairs = false);

}  // namespace planemap::testing
