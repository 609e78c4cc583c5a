// Signed maps (format 1.3, docs/signing.md): keygen, sign, and readMap with a trusted key,
// which refuses an unsigned map, a map signed by another key, and any map whose bytes changed
// after signing (a single byte anywhere, swapped signatures, truncation, appended bytes),
// each with its own one-line message naming the file; without a key unsigned and signed maps
// load alike. Also libsodium's SHA-256 against the FIPS 180-4 examples.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "planemap/common/map_io.hpp"
#include "planemap/common/map_signature.hpp"
#include "planemap/crypto/sha256.hpp"
#include "test_support.hpp"

namespace planemap {
namespace {

namespace fs = std::filesystem;
using testing::makeTestMap;
using testing::readFile;

const std::string kV11Fixture = std::string(PLANEMAP_SOURCE_DIR) + "/tests/fixtures/map_v1_1.pmap";

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// A map with a sentinel frame_id: readMap must leave it untouched when it refuses.
Map sentinel() {
  Map m;
  m.meta.frame_id = "untouched";
  return m;
}

class MapSigningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratchDir(std::string("signing_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    path_ = dir_ + "/map.pmap";
    ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
    ASSERT_TRUE(generateKeyFiles(dir_ + "/ci", dir_ + "/ci.pub", false, &pub_).ok());
    ASSERT_TRUE(readSecretKeyFile(dir_ + "/ci", &key_).ok());
    ASSERT_TRUE(generateKeyFiles(dir_ + "/other", dir_ + "/other.pub", false, &other_pub_).ok());
    ASSERT_TRUE(readSecretKeyFile(dir_ + "/other", &other_key_).ok());
  }

  Status loadTrusted(const std::string& path, const PublicKey& key, Map* out = nullptr) {
    MapReadOptions options;
    options.trusted_key = key;
    Map m = sentinel();
    const Status s = readMap(path, &m, options);
    if (!s.ok()) {
      EXPECT_EQ(m.meta.frame_id, "untouched") << "a refused map must leave the output alone";
      EXPECT_TRUE(m.planes.empty());
      // One line, naming the file first.
      EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
      EXPECT_EQ(s.message().rfind(path + ": refused: ", 0), 0u) << s.message();
    }
    if (out) *out = std::move(m);
    return s;
  }

  static Status loadPlain(const std::string& path) {
    Map m;
    return readMap(path, &m);
  }

  std::string dir_, path_;
  PublicKey pub_{}, other_pub_{};
  SecretKey key_, other_key_;
};

TEST(Sha256, MatchesTheFips180Examples) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // Fed in uneven pieces, the same digest as at once.
  const std::string million(1000000, 'a');
  Sha256 h;
  for (std::size_t at = 0, step = 1; at < million.size(); at += step, step = step * 3 % 1000 + 1) {
    h.update(million.data() + at, std::min(step, million.size() - at));
  }
  EXPECT_EQ(h.hex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_F(MapSigningTest, KeygenWritesAnOwnerOnlySecretAndNeverReplacesAKey) {
  struct stat st {};
  ASSERT_EQ(::stat((dir_ + "/ci").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat((dir_ + "/ci.pub").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  EXPECT_EQ(key_.publicKey(), pub_);
  EXPECT_NE(pub_, other_pub_);
  EXPECT_EQ(keyId(pub_).size(), 16u);
  PublicKey read{};
  ASSERT_TRUE(readPublicKeyFile(dir_ + "/ci.pub", &read).ok());
  EXPECT_EQ(read, pub_);

  const std::string before = readFile(dir_ + "/ci");
  Status s = generateKeyFiles(dir_ + "/ci", dir_ + "/ci.pub", false);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("--force"), std::string::npos) << s.message();
  EXPECT_EQ(readFile(dir_ + "/ci"), before);
  ASSERT_TRUE(generateKeyFiles(dir_ + "/ci", dir_ + "/ci.pub", true).ok());
  EXPECT_NE(readFile(dir_ + "/ci"), before);
}

TEST_F(MapSigningTest, KeyFilesAreCheckedAndExplained) {
  ASSERT_EQ(::chmod((dir_ + "/ci").c_str(), 0644), 0);
  SecretKey k;
  Status s = readSecretKeyFile(dir_ + "/ci", &k);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("chmod 600 " + dir_ + "/ci"), std::string::npos) << s.message();
  ASSERT_EQ(::chmod((dir_ + "/ci").c_str(), 0600), 0);

  PublicKey p{};
  s = readPublicKeyFile(dir_ + "/ci", &p);  // the secret where the public key belongs
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("this is a secret key"), std::string::npos) << s.message();
  s = readPublicKeyFile(path_, &p);  // not a key at all
  EXPECT_EQ(s.code(), StatusCode::kBadFormat);
  EXPECT_NE(s.message().find("not a public key file"), std::string::npos) << s.message();
  s = readPublicKeyFile(dir_ + "/absent.pub", &p);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
}

TEST_F(MapSigningTest, ASignedMapLoadsWithItsKeyAndWithoutAny) {
  ASSERT_TRUE(signMapFile(path_, key_).ok());
  Map m;
  const Status s = loadTrusted(path_, pub_, &m);
  ASSERT_TRUE(s.ok()) << s.toString();
  EXPECT_EQ(mapContentSha256(m), mapContentSha256(makeTestMap()));
  EXPECT_TRUE(loadPlain(path_).ok());  // no key configured: signed maps load as any other
  MapSignatureInfo info;
  ASSERT_TRUE(readMapSignatureInfo(path_, &info).ok());
  EXPECT_TRUE(info.has_block);
  EXPECT_TRUE(info.is_signed);
  EXPECT_EQ(info.signer, pub_);
  EXPECT_EQ(info.signed_bytes, fs::file_size(path_));
}

TEST_F(MapSigningTest, SigningChangesOnlyTheSignatureBlockAndKeepsTheFileMode) {
  ASSERT_EQ(::chmod(path_.c_str(), 0640), 0);
  const std::string before = readFile(path_);
  ASSERT_TRUE(signMapFile(path_, key_).ok());
  const std::string after = readFile(path_);
  ASSERT_EQ(after.size(), before.size());
  EXPECT_EQ(after.substr(kSignatureBlockBytes), before.substr(kSignatureBlockBytes));
  EXPECT_NE(after.substr(0, kSignatureBlockBytes), before.substr(0, kSignatureBlockBytes));
  struct stat st {};
  ASSERT_EQ(::stat(path_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  // No temporary left beside it.
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
  // Signing again with another key replaces the signature.
  ASSERT_TRUE(signMapFile(path_, other_key_).ok());
  EXPECT_EQ(loadTrusted(path_, other_pub_).code(), StatusCode::kOk);
  EXPECT_EQ(loadTrusted(path_, pub_).code(), StatusCode::kUntrustedKey);
}

TEST_F(MapSigningTest, AnUnsignedMapIsRefusedWithAKeyAndLoadsWithout) {
  EXPECT_TRUE(loadPlain(path_).ok());
  Status s = loadTrusted(path_, pub_);
  EXPECT_EQ(s.code(), StatusCode::kNotSigned) << s.toString();
  EXPECT_NE(s.message().find("not signed"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("planemapc sign"), std::string::npos) << s.message();

  // Maps of the formats before the signature block: loadable without a key, unsigned with one.
  MapWriteConfig v12;
  v12.format_minor = 2;
  const std::string old = dir_ + "/v1_2.pmap";
  ASSERT_TRUE(writeMap(makeTestMap(), old, v12).ok());
  EXPECT_TRUE(loadPlain(old).ok());
  EXPECT_TRUE(loadPlain(kV11Fixture).ok());
  s = loadTrusted(old, pub_);
  EXPECT_EQ(s.code(), StatusCode::kNotSigned) << s.toString();
  EXPECT_NE(s.message().find("format 1.2 or older"), std::string::npos) << s.message();
  EXPECT_EQ(loadTrusted(kV11Fixture, pub_).code(), StatusCode::kNotSigned);
  // And sign refuses them with the way out.
  s = signMapFile(old, key_);
  EXPECT_EQ(s.code(), StatusCode::kBadFormat);
  EXPECT_NE(s.message().find("no signature block"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("rebuild"), std::string::npos) << s.message();
}

TEST_F(MapSigningTest, AMapSignedByAnotherKeyIsRefused) {
  ASSERT_TRUE(signMapFile(path_, other_key_).ok());
  const Status s = loadTrusted(path_, pub_);
  EXPECT_EQ(s.code(), StatusCode::kUntrustedKey) << s.toString();
  EXPECT_NE(s.message().find("signed by key " + keyId(other_pub_) + ", not by the trusted key " + keyId(pub_)),
            std::string::npos)
      << s.message();
}

TEST_F(MapSigningTest, SignRefusesAMapThatDoesNotLoad) {
  std::string bytes = readFile(path_);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  writeBytes(path_, bytes);
  const Status s = signMapFile(path_, key_);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("refusing to sign a map that does not load"), std::string::npos) << s.message();
  EXPECT_EQ(readFile(path_), bytes);  // untouched
}

// Every byte of the signed file matters: each byte in turn (the signature block, the HDF5
// superblock, object headers, chunk indices, chunks, free space, the last byte), changed by
// one bit and by 0xff, is refused with a key configured, and nothing is read into the output.
TEST_F(MapSigningTest, ASingleChangedByteAnywhereIsRefused) {
  ASSERT_TRUE(signMapFile(path_, key_).ok());
  const std::string bytes = readFile(path_);
  std::vector<std::size_t> offsets(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) offsets[i] = i;
  const int fd = ::open(path_.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  std::map<StatusCode, long> codes;
  long loaded = 0;
  for (const std::size_t i : offsets) {
    for (const unsigned char mask : {static_cast<unsigned char>(1u << (i % 8)), static_cast<unsigned char>(0xff)}) {
      const char changed = static_cast<char>(static_cast<unsigned char>(bytes[i]) ^ mask);
      ASSERT_EQ(::pwrite(fd, &changed, 1, static_cast<off_t>(i)), 1);
      const Status s = loadTrusted(path_, pub_);
      ASSERT_EQ(::pwrite(fd, &bytes[i], 1, static_cast<off_t>(i)), 1);
      ++codes[s.code()];
      if (s.ok()) {
        ++loaded;
        ADD_FAILURE() << "byte " << i << " changed (mask " << int(mask) << ") and the map loaded";
      }
    }
  }
  ::close(fd);
  std::printf("every one of %zu bytes changed, 2 ways each: loaded %ld\n", bytes.size(), loaded);
  for (const auto& [code, n] : codes) std::printf("  %s: %ld\n", toString(code), n);
  EXPECT_EQ(loaded, 0);
  EXPECT_GT(codes[StatusCode::kSignatureMismatch], 0);
  EXPECT_TRUE(loadTrusted(path_, pub_).ok());  // every byte restored
}

TEST_F(MapSigningTest, SwappedSignaturesAreRefused) {
  // A second map of other contents, signed by the same key.
  Map other_map = makeTestMap();
  other_map.meta.frame_id = "another_building";
  const std::string other = dir_ + "/other.pmap";
  ASSERT_TRUE(writeMap(other_map, other).ok());
  ASSERT_TRUE(signMapFile(path_, key_).ok());
  ASSERT_TRUE(signMapFile(other, key_).ok());
  ASSERT_TRUE(loadTrusted(other, pub_).ok());
  const std::string a = readFile(path_), b = readFile(other);

  // The whole signature block of one on the other.
  std::string swapped = b.substr(0, kSignatureBlockBytes) + a.substr(kSignatureBlockBytes);
  writeBytes(path_, swapped);
  Status s = loadTrusted(path_, pub_);
  EXPECT_EQ(s.code(), StatusCode::kSignatureMismatch) << s.toString();
  EXPECT_NE(s.message().find("changed after signing"), std::string::npos) << s.message();

  // Only the 64 signature bytes, with this file's own size in the block.
  swapped = a;
  swapped.replace(64, 64, b.substr(64, 64));
  writeBytes(path_, swapped);
  s = loadTrusted(path_, pub_);
  EXPECT_EQ(s.code(), StatusCode::kSignatureMismatch) << s.toString();
  EXPECT_NE(s.message().find("does not match"), std::string::npos) << s.message();
  writeBytes(path_, a);
  EXPECT_TRUE(loadTrusted(path_, pub_).ok());
}

TEST_F(MapSigningTest, TruncatedOrExtendedMapsAreRefused) {
  ASSERT_TRUE(signMapFile(path_, key_).ok());
  const std::string bytes = readFile(path_);
  for (const std::size_t keep : {bytes.size() - 1, bytes.size() - 100, bytes.size() / 2, kSignatureBlockBytes + 8,
                                 kSignatureBlockBytes, std::size_t{128}, std::size_t{0}}) {
    writeBytes(path_, bytes.substr(0, keep));
    const Status s = loadTrusted(path_, pub_);
    EXPECT_FALSE(s.ok()) << "truncated to " << keep;
    if (keep >= kSignatureBlockBytes) {
      EXPECT_EQ(s.code(), StatusCode::kSignatureMismatch) << s.toString();
      EXPECT_NE(s.message().find("truncated or appended to"), std::string::npos) << s.message();
    }
  }
  writeBytes(path_, bytes + std::string(1, '\0'));
  const Status s = loadTrusted(path_, pub_);
  EXPECT_EQ(s.code(), StatusCode::kSignatureMismatch) << s.toString();
  // The file's size stated in the block, changed to match a truncation, fails the signature.
  std::string shorter = bytes.substr(0, bytes.size() - 1);
  const std::uint64_t n = shorter.size();
  for (int k = 0; k < 8; ++k) shorter[24 + static_cast<std::size_t>(k)] = static_cast<char>((n >> (8 * k)) & 0xff);
  writeBytes(path_, shorter);
  EXPECT_EQ(loadTrusted(path_, pub_).code(), StatusCode::kSignatureMismatch);
}

TEST_F(MapSigningTest, AChangedSignatureBlockIsRefusedWithoutAKeyToo) {
  std::string bytes = readFile(path_);
  bytes[300] = 1;  // padding the format keeps zero
  writeBytes(path_, bytes);
  const Status s = loadPlain(path_);
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_NE(s.message().find("signature block"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace planemap
