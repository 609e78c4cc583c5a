#pragma once
// Ed25519 signatures (libsodium), in the prehashed form of RFC 8032 (Ed25519ph,
// crypto_sign_init / update / final): a message in several parts, streamed, never copied into
// one buffer. Only what signing a map needs; libsodium stays out of this header.
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

namespace planemap::crypto {

using Seed = std::array<std::uint8_t, 32>;       ///< the secret: 32 random bytes
using PublicKey = std::array<std::uint8_t, 32>;
using Signature = std::array<std::uint8_t, 64>;

/// One part of a message.
struct Bytes {
  const void* data = nullptr;
  std::size_t size = 0;
};

/// Initialises libsodium once (thread-safe); false when it cannot (no entropy source).
bool available();

/// A new secret from the system's random source; false when libsodium is not available().
bool randomSeed(Seed* seed);

/// The public key of a secret.
PublicKey publicKeyOf(const Seed& seed);

/// Ed25519ph signature over the concatenation of `parts`.
Signature sign(const Seed& seed, std::initializer_list<Bytes> parts);

/// Whether `signature` is `key`'s Ed25519ph signature over the concatenation of `parts`.
bool verify(const PublicKey& key, const Signature& signature, std::initializer_list<Bytes> parts);

/// Overwrites `n` bytes so that the compiler cannot drop it (for secrets).
void wipe(void* data, std::size_t n);

}  // namespace planemap::crypto
