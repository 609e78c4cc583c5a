#pragma once
// The real point clouds of ../shared/data: their paths, and the skip when they are absent.
#include <filesystem>
#include <string>

namespace planemap::testing {

/// Path of a file in ../shared/data (PLANEMAP_SHARED_DATA_DIR, set by the build).
inline std::string dataFile(const std::string& name) { return std::string(PLANEMAP_SHARED_DATA_DIR) + "/" + name; }

}  // namespace planemap::testing

/// Skips the test, saying why, when ../shared/data has no file `name`.
#define REQUIRE_SHARED_DATA(name)                                                                     \
  if (!std::filesystem::exists(::planemap::testing::dataFile(name)))                                  \
  GTEST_SKIP() << "skipped: " << ::planemap::testing::dataFile(name)                                  \
               << " is absent (../shared/data sits beside the clone in CI)"
