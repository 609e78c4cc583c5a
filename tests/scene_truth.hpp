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

/// Issue 3's thresholds. A scene whose stairs docs/compiler-results.md lists as short of them
/// may loosen the stair ones: a stair beyond the threshold but within the loosened one
/// is reported as a known gap, beyond both it fails.
struct TruthTolerances {
  double stair_area_fraction = 0.15;  ///< Safe area of a stair plane within this fraction of the truth
  double stair_line_m = 0.10;         ///< a stair's connection line within this of the truth
};

TruthComparison compareToTruth(const scenes::Scene& scene, const scenes::GroundTruth& truth, const Map& map,
                               const TruthTolerances& tolerances = {});

}  // namespace planemap::testing
