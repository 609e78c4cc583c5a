#pragma once
// SHA-256 per FIPS 180-4: the input-cloud digests and the content hash stored in each map.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace planemap {

/// Incremental SHA-256: update() any number of times, then hex() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t bytes);
  /// The digest of everything given so far, as 64 lowercase hex digits. Ends the hash.
  std::string hex();

 private:
  std::array<std::uint32_t, 8> h_;
  unsigned char block_[64];
  std::size_t fill_ = 0;      ///< bytes waiting in block_
  std::uint64_t length_ = 0;  ///< bytes given in all
};

/// SHA-256 of `bytes`, 64 lowercase hex digits.
std::string sha256Hex(const std::string& bytes);

}  // namespace planemap
