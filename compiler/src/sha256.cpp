// The input-cloud digests: planemap::crypto's SHA-256 (libsodium), which also hashes each map's contents.
#include <string>

#include "planemap/crypto/sha256.hpp"

namespace planemap::compiler {

std::string sha256Hex(const std::string& bytes) { return planemap::sha256Hex(bytes); }

}  // namespace planemap::compiler
