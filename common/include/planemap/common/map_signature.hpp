#pragma once
// Signed maps (format 1.3): an Ed25519 signature over every byte of a map file but the
// signature itself, kept in the file's 512-byte HDF5 userblock, the "signature block"
// (schemas/pmap_v1.md); the key files of `planemapc keygen`. The cryptography is
// planemap::crypto's (libsodium), linked privately: nothing of it shows here.
// Loading with a trusted key: readMap(path, map, MapReadOptions) in map_io.hpp.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"

namespace planemap {

/// An Ed25519 public key: what a robot trusts (planemapc keygen's .pub file).
using PublicKey = std::array<std::uint8_t, 32>;

/// An Ed25519 secret key (its 32-byte seed), wiped when destroyed.
class SecretKey {
 public:
  SecretKey() = default;
  SecretKey(const SecretKey& other) = default;
  SecretKey& operator=(const SecretKey& other) = default;
  ~SecretKey();
  std::array<std::uint8_t, 32> seed{};
  PublicKey publicKey() const;
};

/// Names a key in messages: 16 hex digits, the start of SHA-256 of the public key.
std::string keyId(const PublicKey& key);

/// Bytes of the signature block at the start of every format 1.3 map (its HDF5 userblock).
constexpr std::size_t kSignatureBlockBytes = 512;

/// Writes a new key pair: the secret key to `secret_path` with mode 0600 (owner only) and the
/// public key to `public_path`, each atomically. Refuses to replace an existing file unless
/// `overwrite`. `made` (optional) receives the public key.
Status generateKeyFiles(const std::string& secret_path, const std::string& public_path, bool overwrite,
                        PublicKey* made = nullptr);

/// Reads a public key file ("planemap-ed25519-public" and 64 hex digits).
Status readPublicKeyFile(const std::string& path, PublicKey* key);

/// Reads a secret key file ("planemap-ed25519-secret" and 64 hex digits). Refuses a file that
/// its group or others may read or write (as ssh does): chmod 600 it.
Status readSecretKeyFile(const std::string& path, SecretKey* key);

/// What a map file's signature block says, unchecked against any key.
struct MapSignatureInfo {
  bool has_block = false;   ///< a signature block (format 1.3 and later)
  bool is_signed = false;   ///< filled in by signMapFile
  PublicKey signer{};       ///< when signed
  std::uint64_t signed_bytes = 0;  ///< the file's size when it was signed
};
Status readMapSignatureInfo(const std::string& path, MapSignatureInfo* info);

/// Signs a map file in place: checks that it loads (readMap), fills its signature block with
/// the signer's public key, the file's size and the signature, and replaces the file
/// atomically (a temporary file beside it, then a rename; its mode kept). Refuses a file with
/// no signature block (format 1.2 and older: rebuild it). An earlier signature is replaced.
Status signMapFile(const std::string& path, const SecretKey& key, const MapLimits& limits = {});

namespace detail {
/// The 16-byte tag that opens a signature block.
std::string signatureBlockTag();
/// The signature check of readMap on a file's bytes: kNotSigned, kUntrustedKey or
/// kSignatureMismatch with a message naming `path` and the cause, or Ok.
Status verifyMapSignature(const std::string& path, const std::string& bytes, const PublicKey& trusted);
/// Checks a format 1.3 signature block without a key: its tag, state and zero padding
/// (a changed byte there is refused even where no key is configured). `what` prefixes messages.
Status checkSignatureBlock(const unsigned char* block, std::size_t size);
}  // namespace detail

}  // namespace planemap
