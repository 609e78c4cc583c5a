#pragma once
// The machine-readable map-file layout (schemas/pmap_v1.layout), compiled into the library.
// Knows nothing of HDF5: map_io.cpp checks files against it.
#include <string>
#include <vector>

#include "planemap/common/status.hpp"

namespace planemap {

constexpr int kFormatVersionMajor = 1;
constexpr int kFormatVersionMinor = 3;
/// The first minor version written in HDF5's latest file format with /:content_sha256.
constexpr int kFirstHashedFormatMinor = 2;
/// The first minor version with the 512-byte signature block (the HDF5 userblock) that
/// `planemapc sign` fills in (map_signature.hpp).
constexpr int kFirstSignableFormatMinor = 3;
constexpr const char* kFormatTag = "planemap";

enum class LayoutKind { kAttribute, kGroup, kDataset };
enum class LayoutDtype { kNone, kString, kInt32, kUint8, kFloat32, kFloat64 };

struct LayoutEntry {
  LayoutKind kind = LayoutKind::kGroup;
  std::string path;   ///< group path ("/planes/{plane}") or dataset path
  std::string name;   ///< attribute name; empty for groups and datasets
  LayoutDtype dtype = LayoutDtype::kNone;
  bool scalar = true;                 ///< true when the shape is "scalar" or "-"
  std::vector<std::string> shape;     ///< dimension tokens: integers or symbols
  std::string unit;
  std::string frame;
  bool optional = false;  ///< may be absent (added by a minor version; a seventh column "optional")
  int line = 0;  ///< line in the layout file, for messages
};

/// Parses layout text. Refuses unknown kinds, dtypes or malformed shapes, naming the line.
Status parseLayout(const std::string& text, std::vector<LayoutEntry>* entries);

/// The v1 layout shipped with the library (parsed once; the text is the schema file).
const std::vector<LayoutEntry>& mapLayoutV1();
/// The raw text of schemas/pmap_v1.layout as compiled in.
const std::string& mapLayoutV1Text();

const char* toString(LayoutDtype dtype);

}  // namespace planemap
