// Format 1.2's checksummed metadata and content hash: every byte of a written map flipped in
// turn, in its metadata and in its data, is refused or leaves what the loader reads unchanged;
// a 1.1 file (a fixture written by the build before 1.2, and the old path of writeMap) loads.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include "map_file_test.hpp"
#include "planemap/common/map_io.hpp"
#include "test_support.hpp"

namespace planemap {
namespace {

namespace fs = std::filesystem;
using testing::makeTestMap;

const std::string kV11Fixture = std::string(PLANEMAP_SOURCE_DIR) + "/tests/fixtures/map_v1_1.pmap";

/// Byte ranges [begin, end) of the file holding chunk data (everything else is metadata:
/// superblock, object headers with their attributes, chunk indices, free space).
std::vector<std::pair<haddr_t, haddr_t>> chunkRanges(const std::string& path) {
  std::vector<std::pair<haddr_t, haddr_t>> ranges;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  hsize_t userblock = 0;
  const hid_t fcpl = H5Fget_create_plist(f);
  H5Pget_userblock(fcpl, &userblock);
  H5Pclose(fcpl);
  std::vector<std::string> datasets = {"/connections/planes", "/connections/endpoints", "/connections/status",
                                       "/graph/vertex_positions", "/graph/vertex_connection", "/graph/edge_vertices",
                                       "/graph/edge_plane", "/graph/edge_cost"};
  for (const char* base : {"/planes/000000", "/planes/000001"}) {
    for (const char* name : {"world_from_plane", "polygon", "grid_origin", "states", "esdf"}) {
      datasets.push_back(std::string(base) + "/" + name);
    }
  }
  for (const std::string& name : datasets) {
    const hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    EXPECT_GE(ds, 0) << name;
    const hid_t space = H5Dget_space(ds);
    hsize_t n = 0;
    if (H5Dget_num_chunks(ds, space, &n) >= 0) {
      for (hsize_t i = 0; i < n; ++i) {
        hsize_t offset[3] = {0, 0, 0};
        unsigned mask = 0;
        haddr_t addr = 0;
        hsize_t size = 0;
        // HDF5 addresses count from the end of the userblock (the signature block of 1.3).
        if (H5Dget_chunk_info(ds, space, i, offset, &mask, &addr, &size) >= 0) {
          ranges.emplace_back(userblock + addr, userblock + addr + size);
        }
      }
    }
    H5Sclose(space);
    H5Dclose(ds);
  }
  H5Fclose(f);
  return ranges;
}

struct FlipCounts {
  long flips = 0;
  long refused_metadata = 0, refused_data = 0;
  long same_metadata = 0, same_data = 0;          ///< loaded, and what the loader reads is unchanged
  long changed_metadata = 0, changed_data = 0;    ///< loaded with different contents: the hole
  std::map<StatusCode, long> codes;                ///< refusals by status
  std::vector<std::string> changed;                ///< where, for the message
  double seconds = 0;
};

/// Flips one bit of every `stride`-th byte of `path` in turn (bit i % 8 of byte i), loads it,
/// and counts: refused, loaded unchanged or loaded changed (by the content hash of format
/// `minor` of the loaded map against the original's). The file is restored after each flip.
FlipCounts flipEveryByte(const std::string& path, const Map& original, int minor, std::size_t stride = 1) {
  FlipCounts c;
  const std::string want = mapContentSha256(original, kFormatVersionMajor, minor);
  const auto ranges = chunkRanges(path);
  const std::string bytes = testing::readFile(path);
  const int fd = ::open(path.c_str(), O_WRONLY);
  EXPECT_GE(fd, 0);
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < bytes.size(); i += stride) {
    bool data = false;
    for (const auto& r : ranges) data = data || (i >= r.first && i < r.second);
    const char flipped = static_cast<char>(bytes[i] ^ (1 << (i % 8)));
    EXPECT_EQ(::pwrite(fd, &flipped, 1, static_cast<off_t>(i)), 1);
    Map loaded;
    const Status s = readMap(path, &loaded);
    EXPECT_EQ(::pwrite(fd, &bytes[i], 1, static_cast<off_t>(i)), 1);
    ++c.flips;
    if (!s.ok()) {
      ++(data ? c.refused_data : c.refused_metadata);
      ++c.codes[s.code()];
      // One line naming the file and the cause.
      EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
      EXPECT_EQ(s.message().rfind(path, 0), 0u) << s.message();
    } else if (mapContentSha256(loaded, kFormatVersionMajor, minor) == want) {
      ++(data ? c.same_data : c.same_metadata);
    } else {
      ++(data ? c.changed_data : c.changed_metadata);
      if (c.changed.size() < 10) c.changed.push_back("byte " + std::to_string(i) + (data ? " (data)" : " (metadata)"));
    }
  }
  ::close(fd);
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

void print(const char* what, const FlipCounts& c) {
  std::printf("%s: %ld bit flips (one a byte) in %.1f s: metadata refused %ld, unchanged %ld, changed undetected %ld; "
              "data refused %ld, unchanged %ld, changed undetected %ld\n",
              what, c.flips, c.seconds, c.refused_metadata, c.same_metadata, c.changed_metadata, c.refused_data,
              c.same_data, c.changed_data);
  for (const auto& [code, n] : c.codes) std::printf("  refused as %s: %ld\n", toString(code), n);
  for (const std::string& w : c.changed) std::printf("  changed and loaded: %s\n", w.c_str());
}

class MapIntegrityTest : public testing::MapFileTest {
 protected:
  MapIntegrityTest() : MapFileTest("integrity_") {}

  Status load() {
    Map m;
    return readMap(path_, &m);
  }
};

TEST_F(MapIntegrityTest, WritesTheLatestHdf5FormatWithTheContentHash) {
  const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5F_info2_t info;
  ASSERT_GE(H5Fget_info2(f, &info), 0);
  EXPECT_GE(info.super.version, 2u);  // superblock 2 and later carry a checksum (1.10 writes 3)
  const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
  int version[2] = {0, 0};
  ASSERT_GE(H5Aread(a, H5T_NATIVE_INT, version), 0);
  H5Aclose(a);
  EXPECT_EQ(version[0], 1);
  EXPECT_EQ(version[1], kFormatVersionMinor);
  const hid_t fcpl = H5Fget_create_plist(f);  // 1.3: the 512-byte signature block first
  hsize_t userblock = 0;
  ASSERT_GE(H5Pget_userblock(fcpl, &userblock), 0);
  H5Pclose(fcpl);
  EXPECT_EQ(userblock, kSignatureBlockBytes);
  const hid_t h = H5Aopen(f, "content_sha256", H5P_DEFAULT);
  ASSERT_GE(h, 0);
  const hid_t type = H5Aget_type(h);
  std::string stored(H5Tget_size(type), '\0');
  ASSERT_GE(H5Aread(h, type, stored.data()), 0);
  H5Tclose(type);
  H5Aclose(h);
  H5Fclose(f);
  stored.resize(stored.find('\0') == std::string::npos ? stored.size() : stored.find('\0'));
  EXPECT_EQ(stored, mapContentSha256(makeTestMap()));
  // The hash depends on every part the loader reads: one value of each changes it.
  const std::string base = mapContentSha256(makeTestMap());
  Map m = makeTestMap();
  m.planes[1].grid.esdf_m[7] += 0.001f;
  EXPECT_NE(mapContentSha256(m), base);
  m = makeTestMap();
  m.planes[0].polygon[2].x() += 1e-9;
  EXPECT_NE(mapContentSha256(m), base);
  m = makeTestMap();
  m.connections[0].status = JoinStatus::kBlocked;
  EXPECT_NE(mapContentSha256(m), base);
  m = makeTestMap();
  m.meta.config_yaml += " ";
  EXPECT_NE(mapContentSha256(m), base);
  m = makeTestMap();
  m.edges[0].cost_m *= 1.0000001;
  EXPECT_NE(mapContentSha256(m), base);
  EXPECT_NE(mapContentSha256(makeTestMap(), 1, 1), base);  // the version too
}

// A value changed by an HDF5 editor, within every rule, is refused by the hash alone; one
// that breaks a rule names the rule and says the hash does not match either.
TEST_F(MapIntegrityTest, AContentChangeIsRefusedNamingTheCause) {
  // (HDF5 1.10.8 fails to rewrite an attribute in place in this file format, "unable to
  // modify record in v2 B-tree": the editor deletes and creates it.)
  auto setAttribute = [&](const char* name, hid_t type, const void* value) {
    const hid_t f = openForEdit();
    const hid_t g = H5Gopen2(f, "/planes/000001", H5P_DEFAULT);
    EXPECT_GE(H5Adelete(g, name), 0);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(g, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(H5Awrite(a, type, value), 0);
    H5Aclose(a);
    H5Sclose(space);
    H5Gclose(g);
    H5Fclose(f);
  };
  const int id = 7;  // any id is within the rules
  setAttribute("id", H5T_STD_I32LE, &id);
  Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kChecksumFailed) << s.toString();
  EXPECT_NE(s.message().find("do not match /:content_sha256"), std::string::npos) << s.message();

  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  const double res = 1e3;  // above the 10 m limit
  setAttribute("resolution_m", H5T_IEEE_F64LE, &res);
  s = load();
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_NE(s.message().find("resolution_m"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("content hash does not match either"), std::string::npos) << s.message();
}

TEST_F(MapIntegrityTest, AFormatOneTwoMapWithoutItsHashOrInTheOldFileFormatIsRefused) {
  hid_t f = openForEdit();
  ASSERT_GE(H5Adelete(f, "content_sha256"), 0);
  H5Fclose(f);
  Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kMissingData) << s.toString();
  EXPECT_NE(s.message().find("/:content_sha256 is missing"), std::string::npos) << s.message();

  // A hash that is not one.
  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  f = openForEdit();
  ASSERT_GE(H5Adelete(f, "content_sha256"), 0);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 4);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(f, "content_sha256", type, space, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(H5Awrite(a, type, "abc"), 0);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
  H5Fclose(f);
  s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_NE(s.message().find("not 64 lowercase hex digits"), std::string::npos) << s.message();

  // A 1.1 file relabelled 1.2: the oldest HDF5 format, whose metadata has no checksums.
  MapWriteConfig old;
  old.format_minor = 1;
  ASSERT_TRUE(writeMap(makeTestMap(), path_, old).ok());
  f = openForEdit();
  const hid_t v = H5Aopen(f, "format_version", H5P_DEFAULT);
  const int version[2] = {1, 2};
  ASSERT_GE(H5Awrite(v, H5T_NATIVE_INT, version), 0);
  H5Aclose(v);
  H5Fclose(f);
  s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_NE(s.message().find("superblock 0"), std::string::npos) << s.message();
}

// A 1.1 map as the build before 1.2 wrote it (tests/fixtures/map_v1_1.pmap: makeTestMap by
// writeMap at commit e0b90d4) loads, without a hash; writeMap's 1.1 path writes the same bytes.
TEST_F(MapIntegrityTest, FormatOneOneMapsStillLoad) {
  Map loaded;
  const Status s = readMap(kV11Fixture, &loaded);
  ASSERT_TRUE(s.ok()) << s.toString();
  EXPECT_EQ(mapContentSha256(loaded, 1, 1), mapContentSha256(makeTestMap(), 1, 1));
  MapWriteConfig old;
  old.format_minor = 1;
  ASSERT_TRUE(writeMap(makeTestMap(), path_, old).ok());
  EXPECT_EQ(testing::readFile(path_), testing::readFile(kV11Fixture));
  const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(H5Aexists(f, "content_sha256"), 0);
  H5Fclose(f);
  MapWriteConfig bad;
  bad.format_minor = 0;
  EXPECT_EQ(writeMap(makeTestMap(), path_, bad).code(), StatusCode::kInvalidArgument);
}

TEST_F(MapIntegrityTest, EveryByteFlippedInAFormatOneTwoMapIsRefusedOrChangesNothingRead) {
  const FlipCounts c = flipEveryByte(path_, makeTestMap(), kFormatVersionMinor);
  print("format 1.3 (unsigned)", c);
  EXPECT_EQ(c.changed_metadata, 0);
  EXPECT_EQ(c.changed_data, 0);
  // Flips were made in both parts, and most of each are refused (the rest fall in bytes no
  // reader uses: padding, free space, unused fields).
  EXPECT_GT(c.refused_metadata, 1000);
  EXPECT_GT(c.refused_data, 1000);
  // The file still loads after the sweep restored every byte.
  EXPECT_TRUE(load().ok());
}

// The same sweep over the 1.1 fixture (59 KB: every third byte, 20 s) finds flips that change
// what is read and still load: the hole 1.2 closes, and evidence that the sweep sees such
// changes. (Every byte: 59 304 flips, 210 such changes, all in metadata; one flip, turning
// the shuffle filter into a second Fletcher32, crashed the loader before the filter order was
// checked: fuzz/regressions/map_loader/filter_shuffle_turned_fletcher32.pmap.)
TEST_F(MapIntegrityTest, TheSameSweepFindsUndetectedChangesInAFormatOneOneMap) {
  fs::copy_file(kV11Fixture, path_, fs::copy_options::overwrite_existing);
  const FlipCounts c = flipEveryByte(path_, makeTestMap(), 1, 3);
  print("format 1.1", c);
  EXPECT_GT(c.changed_metadata, 0);
  EXPECT_EQ(c.changed_data, 0);  // Fletcher32 covered the chunks already
}

}  // namespace
}  // namespace planemap
