#pragma once
// Helpers shared by the tests: a small valid map and a scratch folder.
#include <string>

#include "planemap/common/map.hpp"

namespace planemap::testing {

/// Two planes (a floor and a ramp) with one connection, two vertices and one edge.
Map makeTestMap();

/// A fresh empty folder under the build tree's tmp, unique per test.
std::string scratchDir(const std::string& name);

/// Whole file as bytes.
std::string readFile(const std::string& path);

}  // namespace planemap::testing
