// Ed25519ph through libsodium (see ed25519.hpp).
#include "planemap/crypto/ed25519.hpp"

#include <sodium.h>

namespace planemap::crypto {
namespace {

static_assert(crypto_sign_SEEDBYTES == 32 && crypto_sign_PUBLICKEYBYTES == 32 && crypto_sign_BYTES == 64,
              "libsodium's Ed25519 sizes");

struct SecretKey {
  unsigned char bytes[crypto_sign_SECRETKEYBYTES];
  PublicKey pk{};
  explicit SecretKey(const Seed& seed) { crypto_sign_seed_keypair(pk.data(), bytes, seed.data()); }
  ~SecretKey() { sodium_memzero(bytes, sizeof(bytes)); }
  SecretKey(const SecretKey&) = delete;
  SecretKey& operator=(const SecretKey&) = delete;
};

void absorb(crypto_sign_state* st, std::initializer_list<Bytes> parts) {
  for (const Bytes& b : parts) {
    if (b.size > 0) crypto_sign_update(st, static_cast<const unsigned char*>(b.data), b.size);
  }
}

}  // namespace

bool available() {
  static const bool ok = sodium_init() >= 0;  // 0: initialised now, 1: before; -1: failed
  return ok;
}

bool randomSeed(Seed* seed) {
  if (!available()) return false;
  randombytes_buf(seed->data(), seed->size());
  return true;
}

PublicKey publicKeyOf(const Seed& seed) {
  available();
  return SecretKey(seed).pk;
}

Signature sign(const Seed& seed, std::initializer_list<Bytes> parts) {
  available();
  const SecretKey sk(seed);
  crypto_sign_state st;
  crypto_sign_init(&st);
  absorb(&st, parts);
  Signature sig{};
  crypto_sign_final_create(&st, sig.data(), nullptr, sk.bytes);
  sodium_memzero(&st, sizeof(st));
  return sig;
}

bool verify(const PublicKey& key, const Signature& signature, std::initializer_list<Bytes> parts) {
  available();
  crypto_sign_state st;
  crypto_sign_init(&st);
  absorb(&st, parts);
  // final_verify takes a non-const signature pointer; it does not write through it.
  Signature sig = signature;
  return crypto_sign_final_verify(&st, sig.data(), key.data()) == 0;
}

void wipe(void* data, std::size_t n) { sodium_memzero(data, n); }

}  // namespace planemap::crypto
