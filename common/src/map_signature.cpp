// Signed maps and key files (see map_signature.hpp; the block's layout: schemas/pmap_v1.md,
// "The signature block"). Knows nothing of HDF5 or libsodium: planemap::crypto signs and verifies.
#include "planemap/common/map_signature.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "map_bytes.hpp"
#include "planemap/common/file_write.hpp"
#include "planemap/crypto/ed25519.hpp"
#include "planemap/crypto/sha256.hpp"

namespace planemap {
namespace {

namespace fs = std::filesystem;

// The block: tag [0,16), state [16], zero [17,24), signed size u64 LE [24,32), signer's public
// key [32,64), signature [64,128), zero [128,512). The signature covers kContext, then every
// byte of the file but its own 64: [0,64) and [128,end).
constexpr char kTag[] = "PLANEMAP-SIG-V1\n";
constexpr std::size_t kTagBytes = 16;
constexpr std::size_t kStateAt = 16, kSizeAt = 24, kKeyAt = 32, kSigAt = 64, kSigEnd = 128;
constexpr std::uint8_t kUnsigned = 0, kSigned = 1;
constexpr char kContext[] = "planemap map signature 1";
constexpr const char* kPublicTag = "planemap-ed25519-public";
constexpr const char* kSecretTag = "planemap-ed25519-secret";
constexpr unsigned char kHdf5Signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
static_assert(sizeof(kTag) == kTagBytes + 1, "the tag is 16 bytes");

const unsigned char* ubytes(const std::string& s) { return reinterpret_cast<const unsigned char*>(s.data()); }

bool allZero(const unsigned char* p, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to; ++i) {
    if (p[i] != 0) return false;
  }
  return true;
}

std::uint64_t readU64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

void writeU64(unsigned char* p, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) p[k] = static_cast<unsigned char>(v >> (8 * k));
}

bool hasTag(const unsigned char* block, std::size_t size) {
  return size >= kSignatureBlockBytes && std::memcmp(block, kTag, kTagBytes) == 0;
}

/// An HDF5 superblock right after the block: a map with a userblock whose tag was changed.
bool hdf5AfterBlock(const std::string& bytes) {
  return bytes.size() >= kSignatureBlockBytes + 8 &&
         std::memcmp(bytes.data() + kSignatureBlockBytes, kHdf5Signature, 8) == 0;
}

crypto::Signature signatureOf(const std::string& bytes, const crypto::Seed& seed) {
  return crypto::sign(seed, {{kContext, sizeof(kContext) - 1},
                             {bytes.data(), kSigAt},
                             {bytes.data() + kSigEnd, bytes.size() - kSigEnd}});
}

bool signatureHolds(const std::string& bytes, const PublicKey& key, const crypto::Signature& sig) {
  return crypto::verify(key, sig, {{kContext, sizeof(kContext) - 1},
                                   {bytes.data(), kSigAt},
                                   {bytes.data() + kSigEnd, bytes.size() - kSigEnd}});
}

bool parseHex(const std::string& hex, std::uint8_t* out, std::size_t n) {
  if (hex.size() != 2 * n) return false;
  auto digit = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const int hi = digit(hex[2 * i]), lo = digit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return false;
    out[i] = static_cast<std::uint8_t>(16 * hi + lo);
  }
  return true;
}

/// "<tag> <64 hex digits>" and an optional line break: the 32 bytes, or an error naming the file.
Status readKeyFile(const std::string& path, const char* tag, const char* what, std::uint8_t* out) {
  std::string text;
  const Status s = detail::readWholeFile(path, 4096, "a key file is one line", &text);
  if (s.code() == StatusCode::kNotFound || s.code() == StatusCode::kIoError) {
    return Status(s.code(), s.message() + " (" + what + " key file)");
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  const std::string prefix = std::string(tag) + " ";
  const bool ok = s.ok() && text.compare(0, prefix.size(), prefix) == 0 && parseHex(text.substr(prefix.size()), out, 32);
  crypto::wipe(text.data(), text.size());
  if (!ok) {
    return Status(StatusCode::kBadFormat, path + ": not a " + what + " key file (one line: '" + tag +
                                              "' and 64 hex digits, as planemapc keygen writes)");
  }
  return Status::Ok();
}

}  // namespace

SecretKey::~SecretKey() { crypto::wipe(seed.data(), seed.size()); }

PublicKey SecretKey::publicKey() const { return crypto::publicKeyOf(seed); }

std::string keyId(const PublicKey& key) {
  Sha256 h;
  h.update(key.data(), key.size());
  const auto d = h.digest();
  return toHex(d.data(), 8);
}

Status generateKeyFiles(const std::string& secret_path, const std::string& public_path, bool overwrite,
                        PublicKey* made) {
  if (secret_path == public_path) {
    return Status(StatusCode::kInvalidArgument, "the secret and the public key files must differ (both '" + secret_path + "')");
  }
  if (!overwrite) {
    for (const std::string& p : {secret_path, public_path}) {
      std::error_code ec;
      if (fs::exists(p, ec)) {
        return Status(StatusCode::kInvalidArgument, p + " exists; keygen never replaces a key (pass --force to replace it)");
      }
    }
  }
  SecretKey key;
  if (!crypto::randomSeed(&key.seed)) return Status(StatusCode::kInternal, "libsodium cannot initialise (no random source)");
  const PublicKey pub = key.publicKey();
  std::string secret_text = std::string(kSecretTag) + " " + toHex(key.seed.data(), key.seed.size()) + "\n";
  Status s = writeFileAtomically(secret_path, secret_text, 0600, overwrite);
  crypto::wipe(secret_text.data(), secret_text.size());
  if (!s.ok()) return s;
  s = writeFileAtomically(public_path, std::string(kPublicTag) + " " + toHex(pub.data(), pub.size()) + "\n", 0644,
                                  overwrite);
  if (!s.ok()) return s;
  if (made) *made = pub;
  return Status::Ok();
}

Status readPublicKeyFile(const std::string& path, PublicKey* key) {
  PublicKey k{};
  const Status s = readKeyFile(path, kPublicTag, "public", k.data());
  if (!s.ok()) {
    // A secret key given where the public one belongs: say so rather than "not a key file".
    SecretKey probe;
    if (readKeyFile(path, kSecretTag, "secret", probe.seed.data()).ok()) {
      return Status(StatusCode::kInvalidArgument, path + ": this is a secret key; give the public key (the .pub file "
                                                         "planemapc keygen wrote beside it)");
    }
    return s;
  }
  *key = k;
  return Status::Ok();
}

Status readSecretKeyFile(const std::string& path, SecretKey* key) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Status(StatusCode::kNotFound, path + ": no such file (secret key file)");
  PublicKey probe{};
  if (readKeyFile(path, kPublicTag, "public", probe.data()).ok()) {
    return Status(StatusCode::kInvalidArgument, path + ": this is a public key; signing needs the secret key (the file "
                                                       "planemapc keygen wrote without .pub)");
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return Status(StatusCode::kInvalidArgument, path + ": a secret key that others may read (mode " + mode +
                                                    "); run chmod 600 " + path);
  }
  SecretKey k;
  const Status s = readKeyFile(path, kSecretTag, "secret", k.seed.data());
  if (!s.ok()) return s;
  *key = k;
  return Status::Ok();
}

Status readMapSignatureInfo(const std::string& path, MapSignatureInfo* info) {
  std::string head;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status(StatusCode::kNotFound, path + ": cannot open (" + std::strerror(errno) + ")");
  head.resize(kSignatureBlockBytes + 8);
  const ssize_t n = ::pread(fd, head.data(), head.size(), 0);
  struct stat st {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  ::close(fd);
  if (n < 0 || !stat_ok) return Status(StatusCode::kIoError, path + ": cannot read");
  head.resize(static_cast<std::size_t>(n));
  MapSignatureInfo out;
  const unsigned char* b = ubytes(head);
  if (hasTag(b, head.size())) {
    const Status s = detail::checkSignatureBlock(b, head.size());
    if (!s.ok()) return Status(s.code(), path + ": " + s.message());
    out.has_block = true;
    out.is_signed = b[kStateAt] == kSigned;
    out.signed_bytes = readU64(b + kSizeAt);
    std::memcpy(out.signer.data(), b + kKeyAt, out.signer.size());
  }
  *info = out;
  return Status::Ok();
}

Status signMapFile(const std::string& path, const SecretKey& key, const MapLimits& limits) {
  std::string bytes;
  Status s = detail::readWholeFile(path, limits.max_file_bytes, "MapLimits::max_file_bytes", &bytes);
  if (!s.ok()) return s;
  if (!hasTag(ubytes(bytes), bytes.size())) {
    return Status(StatusCode::kBadFormat, path + ": no signature block (a map of format 1.2 or older, or not a map); "
                                                 "rebuild it with this planemapc, which writes format 1.3, then sign it");
  }
  Map map;
  s = detail::readMapBytes(path, bytes, &map, limits);
  if (!s.ok()) return Status(s.code(), "refusing to sign a map that does not load: " + s.message());
  const PublicKey pub = key.publicKey();
  unsigned char* b = reinterpret_cast<unsigned char*>(bytes.data());
  b[kStateAt] = kSigned;
  writeU64(b + kSizeAt, bytes.size());
  std::memcpy(b + kKeyAt, pub.data(), pub.size());
  const crypto::Signature sig = signatureOf(bytes, key.seed);
  std::memcpy(b + kSigAt, sig.data(), sig.size());
  struct stat st {};
  const mode_t mode = ::stat(path.c_str(), &st) == 0 ? (st.st_mode & 07777) : 0644;
  return writeFileAtomically(path, bytes, mode, true);
}

namespace detail {

std::string signatureBlockTag() { return std::string(kTag, kTagBytes); }

Status checkSignatureBlock(const unsigned char* block, std::size_t size) {
  if (!hasTag(block, size)) return Status(StatusCode::kBadFormat, "the signature block (bytes 0-511) has no tag");
  const std::uint8_t state = block[kStateAt];
  if (state != kUnsigned && state != kSigned) {
    return Status(StatusCode::kBadFormat, "the signature block's state byte is " + std::to_string(state) + " (0 unsigned, 1 signed)");
  }
  if (!allZero(block, kStateAt + 1, kSizeAt) || !allZero(block, kSigEnd, kSignatureBlockBytes) ||
      (state == kUnsigned && !allZero(block, kSizeAt, kSigEnd))) {
    return Status(StatusCode::kBadFormat, "the signature block holds bytes where the format has zeros (corrupted)");
  }
  return Status::Ok();
}

Status verifyMapSignature(const std::string& path, const std::string& bytes, const PublicKey& trusted) {
  const std::string refused = path + ": refused: ";
  const std::string want = "only maps signed by the trusted key " + keyId(trusted) + " load here";
  const unsigned char* b = ubytes(bytes);
  if (!hasTag(b, bytes.size())) {
    if (hdf5AfterBlock(bytes)) {
      return Status(StatusCode::kSignatureMismatch, refused + "its bytes changed after signing (the signature block's tag is gone)");
    }
    return Status(StatusCode::kNotSigned, refused + "not signed (no signature block: a map of format 1.2 or older, or not a "
                                                    "map); " + want);
  }
  if (b[kStateAt] == kUnsigned) {
    return Status(StatusCode::kNotSigned, refused + "not signed (sign it with planemapc sign " + path + " --key KEY); " + want);
  }
  const Status block = checkSignatureBlock(b, bytes.size());
  if (!block.ok()) return Status(StatusCode::kSignatureMismatch, refused + "its bytes changed after signing (" + block.message() + ")");
  const std::uint64_t signed_bytes = readU64(b + kSizeAt);
  if (signed_bytes != bytes.size()) {
    return Status(StatusCode::kSignatureMismatch, refused + "its bytes changed after signing (the file is " +
                                                      std::to_string(bytes.size()) + " bytes, it was signed at " +
                                                      std::to_string(signed_bytes) + ": truncated or appended to)");
  }
  PublicKey signer{};
  std::memcpy(signer.data(), b + kKeyAt, signer.size());
  if (signer != trusted) {
    return Status(StatusCode::kUntrustedKey, refused + "signed by key " + keyId(signer) + ", not by the trusted key " +
                                                 keyId(trusted));
  }
  crypto::Signature sig{};
  std::memcpy(sig.data(), b + kSigAt, sig.size());
  if (!signatureHolds(bytes, trusted, sig)) {
    return Status(StatusCode::kSignatureMismatch, refused + "its bytes changed after signing (the signature by key " +
                                                      keyId(trusted) + " does not match them)");
  }
  return Status::Ok();
}

}  // namespace detail
}  // namespace planemap
