// SHA-256 through libsodium (see sha256.hpp).
#include "planemap/crypto/sha256.hpp"

#include <sodium.h>

#include <new>

namespace planemap {
namespace {

crypto_hash_sha256_state* stateOf(unsigned char* storage) {
  return std::launder(reinterpret_cast<crypto_hash_sha256_state*>(storage));
}

}  // namespace

static_assert(sizeof(crypto_hash_sha256_state) <= 128, "Sha256::state_ is too small for libsodium's state");
static_assert(alignof(crypto_hash_sha256_state) <= 16, "Sha256::state_ is not aligned enough for libsodium's state");

// SHA-256 needs no sodium_init(): it neither draws random bytes nor picks an implementation.
Sha256::Sha256() { crypto_hash_sha256_init(new (state_) crypto_hash_sha256_state); }

void Sha256::update(const void* data, std::size_t bytes) {
  crypto_hash_sha256_update(stateOf(state_), static_cast<const unsigned char*>(data), bytes);
}

std::array<std::uint8_t, 32> Sha256::digest() {
  std::array<std::uint8_t, 32> out{};
  crypto_hash_sha256_final(stateOf(state_), out.data());
  return out;
}

std::string Sha256::hex() {
  const std::array<std::uint8_t, 32> d = digest();
  return toHex(d.data(), d.size());
}

std::string sha256Hex(const std::string& bytes) {
  Sha256 h;
  h.update(bytes.data(), bytes.size());
  return h.hex();
}

std::string toHex(const std::uint8_t* data, std::size_t n) {
  static const char* const kDigits = "0123456789abcdef";
  std::string out(2 * n, '0');
  for (std::size_t i = 0; i < n; ++i) {
    out[2 * i] = kDigits[data[i] >> 4];
    out[2 * i + 1] = kDigits[data[i] & 15];
  }
  return out;
}

}  // namespace planemap
