#pragma once
// SHA-256 (libsodium's crypto_hash_sha256): the input-cloud digests and the content hash
// stored in each map. libsodium stays out of this header.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace planemap {

/// Incremental SHA-256: update() any number of times, then hex() or digest() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t bytes);
  /// The digest of everything given so far. Ends the hash.
  std::array<std::uint8_t, 32> digest();
  /// The digest as 64 lowercase hex digits. Ends the hash.
  std::string hex();

 private:
  alignas(16) unsigned char state_[128];  ///< libsodium's crypto_hash_sha256_state (checked in sha256.cpp)
};

/// SHA-256 of `bytes`, 64 lowercase hex digits.
std::string sha256Hex(const std::string& bytes);

/// Lowercase hex of `n` bytes.
std::string toHex(const std::uint8_t* data, std::size_t n);

}  // namespace planemap
