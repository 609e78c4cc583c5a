#pragma once
// Reading, writing and validating .pmap files (HDF5). The only header of planemap whose
// implementation knows HDF5; it exposes none of it.
#include <optional>
#include <string>

#include "planemap/common/map.hpp"
#include "planemap/common/map_layout.hpp"
#include "planemap/common/map_signature.hpp"
#include "planemap/common/status.hpp"

namespace planemap {

struct MapWriteConfig {
  int deflate_level = 6;   ///< zlib level 0..9 for every dataset
  bool checksums = true;   ///< Fletcher32 per chunk (readers verify it)
  /// Format minor version to write: 3 (the default) writes HDF5's latest file format, whose
  /// superblock, object headers, attributes and chunk indices carry checksums, the content
  /// hash /:content_sha256, and a 512-byte signature block before the HDF5 bytes (unsigned
  /// until `planemapc sign`); 2 the same without the signature block, as builds before 1.3
  /// did; 1 a format 1.1 file as builds before 1.2 did (HDF5's oldest file format, no content
  /// hash). 1 and 2 are for readers of older builds and for tests.
  int format_minor = kFormatVersionMinor;
};

/// Writes `map` to `path` atomically: a temporary file in the same folder, then a rename.
/// Refuses a map that fails validateMap(). Never leaves a partial file behind.
Status writeMap(const Map& map, const std::string& path, const MapWriteConfig& config = {});

/// Reads and fully validates a map file, trusting nothing in it: every link a hard link
/// inside the file (no external or soft links); every attribute's type class, string kind
/// (fixed length only) and dataspace checked before it is read; the format tag, major version
/// and units; every declared size against `limits` and every dataset's dtype, shape, layout
/// (no virtual datasets, no external storage), filters and written storage before anything
/// is allocated; checksums; then validateMap() and, from format 1.2, the content hash (a map
/// whose contents differ from the hash is `checksum_failed`); from format 1.3 a well-formed
/// signature block (its signature is checked only with MapReadOptions::trusted_key). Never throws: on failure `map` is untouched
/// and the message names the file, the dataset or attribute and the rule.
Status readMap(const std::string& path, Map* map, const MapLimits& limits = {});

struct MapReadOptions {
  MapLimits limits;
  /// When set, only a map signed by this key loads (planemapc sign): an unsigned map is
  /// refused as `not_signed`, one signed by another key as `untrusted_key`, one whose bytes
  /// changed after signing (any byte, the file's length included) as `signature_mismatch`,
  /// each with a message naming the file and the cause. The file is read into memory once
  /// (up to limits.max_file_bytes), its signature checked, and those same bytes parsed.
  /// Unset: signatures are not checked, and unsigned maps load.
  std::optional<PublicKey> trusted_key;
};

/// readMap with options: the limits and, optionally, the one key whose signature a map must carry.
/// (Pass MapLimits or MapReadOptions by name: `readMap(path, &map, {})` is ambiguous.)
Status readMap(const std::string& path, Map* map, const MapReadOptions& options);

/// The content hash of format 1.2: SHA-256 over a fixed serialisation of everything readMap
/// reads into `map` (the format version, metadata, every plane's attributes, frame, polygon,
/// grid origin, states and distances, the connections with their status, the graph), as 64
/// hex digits. writeMap stores it in /:content_sha256 and readMap compares it.
std::string mapContentSha256(const Map& map, int format_major = kFormatVersionMajor,
                             int format_minor = kFormatVersionMinor);

/// Convenience for API edges: throws planemap::Error on failure.
Map loadMapOrThrow(const std::string& path);
Map loadMapOrThrow(const std::string& path, const MapReadOptions& options);

/// Bytes used by each top-level group ("planes", "connections", "graph") and "total"
/// (the file size), as stored (after compression).
struct MapFileSizes {
  std::size_t planes = 0, connections = 0, graph = 0, total = 0;
};
Status mapFileSizes(const std::string& path, MapFileSizes* sizes);

}  // namespace planemap
