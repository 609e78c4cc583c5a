// libFuzzer target: the PCD, PLY and XYZ readers on arbitrary bytes. The first byte picks the
// format (0 .pcd, 1 .ply, 2 .xyz, by value mod 3), the rest is the file. Every input must
// come back as a Status: no crash, no sanitizer report, no allocation sized from a header
// the bytes cannot back, and an ok read holds only finite points.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "planemap/compiler/cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kExt[] = {".pcd", ".ply", ".xyz"};
  const char* dir = std::getenv("PLANEMAP_FUZZ_DIR");
  const std::string path = std::string(dir && *dir ? dir : "/tmp") + "/planemap-fuzz-" + std::to_string(::getpid()) +
                           kExt[data[0] % 3];
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 1 && std::fwrite(data + 1, 1, size - 1, f) != size - 1) std::abort();
  std::fclose(f);
  planemap::compiler::PointCloud cloud;
  planemap::compiler::CloudLoadStats stats;
  const planemap::Status s = planemap::compiler::loadCloudFile(path, &cloud, &stats);
  std::remove(path.c_str());
  if (s.ok()) {
    for (const auto& p : cloud.points) {
      if (!p.allFinite()) std::abort();
    }
    if (cloud.points.size() + stats.non_finite_dropped != stats.points_read) std::abort();
  } else if (!cloud.points.empty()) {
    std::abort();  // nothing half-read is kept
  }
  return 0;
}
