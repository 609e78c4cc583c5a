#pragma once
// What every program prints for --version: its name and planemap's version, then the map-file
// format versions it reads and writes (schemas/pmap_v1.md), e.g.
//   planemapc 0.1.0
//   map format: reads 1.x (this build knows up to 1.2), writes 1.2
#include <string>

#include "planemap/common/map_layout.hpp"
#include "planemap/version.hpp"

namespace planemap {

/// `reads` / `writes`: whether the program reads / writes map files.
inline std::string versionText(const std::string& program, bool reads, bool writes) {
  const std::string major = std::to_string(kFormatVersionMajor);
  const std::string current = major + "." + std::to_string(kFormatVersionMinor);
  std::string text = program + " " + PLANEMAP_VERSION_STRING + "\nmap format: ";
  if (reads) text += "reads " + major + ".x (this build knows up to " + current + ")";
  if (reads && writes) text += ", ";
  if (writes) text += "writes " + current;
  if (!reads && !writes) text += "none read or written (the maps planemapc " PLANEMAP_VERSION_STRING " writes are " + current + ")";
  return text;
}

}  // namespace planemap
