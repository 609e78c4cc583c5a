#pragma once
// Reading point clouds: PCD (ascii, binary, binary_compressed, and the WIDTH 0 / HEIGHT 0
// header that LiDAR-SLAM tools write), PLY (ascii, binary little and big endian) and
// XYZ / CSV text. Non-finite points are dropped and counted.
#include <cstdint>
#include <string>
#include <vector>

#include "planemap/common/status.hpp"
#include "planemap/compiler/cloud.hpp"

namespace planemap::compiler {

struct CloudLoadStats {
  std::size_t points_read = 0;       ///< points in the files
  std::size_t non_finite_dropped = 0;
  std::vector<std::string> sha256;   ///< hex digest of each file, in order
};

/// Reads one file, chosen by its extension (.pcd, .ply, .xyz, .txt, .csv), and appends
/// its finite points to `cloud`. Names the file and the cause on failure.
Status loadCloudFile(const std::string& path, PointCloud* cloud, CloudLoadStats* stats);

/// Reads and merges several files. Fails on the first bad file, or if nothing finite is left.
Status loadClouds(const std::vector<std::string>& paths, PointCloud* cloud, CloudLoadStats* stats);

/// Refuses an output path that is one of the inputs, also under another name (a symlink, a
/// hard link, "./x.pcd"): compared with std::filesystem::equivalent where the output exists,
/// by weakly_canonical path otherwise. Checked before anything is written.
Status checkOutputNotInput(const std::vector<std::string>& inputs, const std::string& output);

/// Hex SHA-256 of a byte string (FIPS 180-4).
std::string sha256Hex(const std::string& bytes);

}  // namespace planemap::compiler
