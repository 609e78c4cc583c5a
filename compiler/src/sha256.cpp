// The input-cloud digests: common's SHA-256 (which also hashes each map's contents).
#include <string>

#include "planemap/common/sha256.hpp"

namespace planemap::compiler {

std::string sha256Hex(const std::string& bytes) { return planemap::sha256Hex(bytes); }

}  // namespace planemap::compiler
