// Cloud readers: every format round trip, the WIDTH 0 header, refusals, and PCL's own PCD
// reader as the oracle on the real files it accepts.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "planemap/compiler/cloud_io.hpp"
#include "shared_data.hpp"
#include "test_support.hpp"

namespace planemap::compiler {
namespace {


using testing::dataFile;

void writeText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

TEST(CloudIo, ReadsAsciiPcdPlyAndXyzAlike) {
  const std::string dir = testing::scratchDir("cloud_io_formats");
  writeText(dir + "/a.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                            "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3 9\n4 5 6 9\nnan nan nan 9\n");
  writeText(dir + "/a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                            "element face 0\nproperty list uchar int vertex_indices\nend_header\n1 2 3\n4 5 6\nnan 0 0\n");
  writeText(dir + "/a.csv", "x,y,z\n1,2,3\n4,5,6\ninf,0,0\n");
  for (const char* f : {"a.pcd", "a.ply", "a.csv"}) {
    PointCloud c;
    CloudLoadStats st;
    const Status s = loadCloudFile(dir + "/" + f, &c, &st);
    ASSERT_TRUE(s.ok()) << f << ": " << s.toString();
    ASSERT_EQ(c.points.size(), 2u) << f;
    EXPECT_EQ(st.points_read, 3u) << f;
    EXPECT_EQ(st.non_finite_dropped, 1u) << f;
    EXPECT_EQ(c.points[1], Point3f(4, 5, 6)) << f;
    EXPECT_EQ(st.sha256.size(), 1u);
  }
}

TEST(CloudIo, BinaryPlyBothEndiannessAndDoubles) {
  const std::string dir = testing::scratchDir("cloud_io_ply");
  for (const bool big : {false, true}) {
    std::string body;
    for (double v : {1.5, -2.0, 3.25}) {
      unsigned char b[8];
      std::memcpy(b, &v, 8);
      if (big) std::reverse(b, b + 8);
      body.append(reinterpret_cast<char*>(b), 8);
      body.append(1, '\x07');  // a uchar property after each double
    }
    std::string header = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                         " 1.0\nelement vertex 1\nproperty double x\nproperty uchar a\nproperty double y\nproperty uchar b\n"
                         "property double z\nproperty uchar c\nend_header\n";
    writeText(dir + "/b.ply", header + body);
    PointCloud c;
    CloudLoadStats st;
    ASSERT_TRUE(loadCloudFile(dir + "/b.ply", &c, &st).ok());
    ASSERT_EQ(c.points.size(), 1u);
    EXPECT_EQ(c.points[0], Point3f(1.5f, -2.0f, 3.25f)) << (big ? "big" : "little");
  }
}

TEST(CloudIo, RefusesBadFilesNamingTheCause) {
  const std::string dir = testing::scratchDir("cloud_io_bad");
  PointCloud c;
  CloudLoadStats st;
  EXPECT_EQ(loadCloudFile(dir + "/missing.pcd", &c, &st).code(), StatusCode::kNotFound);
  writeText(dir + "/x.las", "whatever");
  Status s = loadCloudFile(dir + "/x.las", &c, &st);
  EXPECT_NE(s.message().find("unknown cloud extension '.las'"), std::string::npos) << s.message();
  writeText(dir + "/t.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\n" +
                                std::string(12 * 4, '\0'));
  s = loadCloudFile(dir + "/t.pcd", &c, &st);
  EXPECT_EQ(s.code(), StatusCode::kBadFormat);
  EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.message();
  EXPECT_TRUE(c.points.empty());  // nothing half-read is kept
  writeText(dir + "/n.xyz", "nan nan nan\nnan 1 2\n");
  s = loadClouds({dir + "/n.xyz"}, &c, &st);
  EXPECT_EQ(s.code(), StatusCode::kEmptyInput);
  EXPECT_NE(s.message().find("NaN or infinite"), std::string::npos) << s.message();
  writeText(dir + "/e.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n");
  PointCloud empty;
  CloudLoadStats est;
  s = loadClouds({dir + "/e.pcd"}, &empty, &est);
  EXPECT_EQ(s.code(), StatusCode::kEmptyInput);
}

// Header counts are checked against the bytes present, without overflow, before anything is
// reserved (issue 16: a POINTS of 1e18 aborted in reserve; SIZE x COUNT and WIDTH x HEIGHT
// overflowed).
TEST(CloudIo, RefusesHeaderCountsTheDataCannotHold) {
  const std::string dir = testing::scratchDir("cloud_io_counts");
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  struct Case {
    const char* what;
    std::string file;
    const char* message;
  };
  const std::string three_points(36, '\0');
  const std::vector<Case> cases = {
      {"binary POINTS 1e18", head + "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 1000000000000000000\nDATA binary\n" + three_points,
       "the header says 1000000000000000000 points"},
      {"ascii POINTS 1e18", head + "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 1000000000000000000\nDATA ascii\n1 2 3\n",
       "the header says 1000000000000000000 points"},
      {"POINTS x 12 bytes overflows", head + "COUNT 1 1 1\nPOINTS 3074457345618258603\nDATA binary\n" + three_points,
       "is truncated"},
      {"WIDTH x HEIGHT overflows", head + "COUNT 1 1 1\nWIDTH 4294967296\nHEIGHT 4294967296\nDATA binary\n" + three_points,
       "overflows"},
      {"POINTS disagrees with WIDTH x HEIGHT", head + "COUNT 1 1 1\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA binary\n" + three_points,
       "disagrees with WIDTH x HEIGHT = 4"},
      {"COUNT of z 2^30", head + "COUNT 1 1 1073741824\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary\n" + three_points,
       "x, y and z must have COUNT 1"},
      {"a field of 4 GiB", "VERSION 0.7\nFIELDS x y z h\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1073741824\nPOINTS 1\n"
                           "DATA binary\n" + three_points,
       "larger than 1 MiB"},
      {"compressed block claims 4 GiB", head + "COUNT 1 1 1\nPOINTS 357913941\nDATA binary_compressed\n" +
                                            std::string("\x10\0\0\0\xfc\xff\xff\xff", 8) + std::string(16, '\0'),
       "cannot hold"},
  };
  for (const Case& c : cases) {
    writeText(dir + "/c.pcd", c.file);
    PointCloud cloud;
    CloudLoadStats st;
    const Status s = loadCloudFile(dir + "/c.pcd", &cloud, &st);
    EXPECT_EQ(s.code(), StatusCode::kBadFormat) << c.what << ": " << s.toString();
    EXPECT_NE(s.message().find(c.message), std::string::npos) << c.what << ": " << s.message();
    EXPECT_TRUE(cloud.points.empty()) << c.what;
  }
  for (const char* format : {"ascii", "binary_little_endian"}) {
    writeText(dir + "/v.ply", std::string("ply\nformat ") + format +
                                  " 1.0\nelement vertex 1000000000000000000\nproperty float x\nproperty float y\n"
                                  "property float z\nend_header\n1 2 3\n");
    PointCloud cloud;
    CloudLoadStats st;
    const Status s = loadCloudFile(dir + "/v.ply", &cloud, &st);
    EXPECT_EQ(s.code(), StatusCode::kBadFormat) << format << ": " << s.toString();
    EXPECT_NE(s.message().find("PLY is truncated: the header says 1000000000000000000 points"), std::string::npos)
        << s.message();
  }
}

// A number beyond float's range is a non-finite point as stored (fuzz_cloud_reader found
// 7.7e81 kept as infinity); every kept fuzz input reads to finite points or a refusal.
TEST(CloudIo, ValuesBeyondFloatRangeAreDroppedAsNonFinite) {
  const std::string dir = testing::scratchDir("cloud_io_float_range");
  writeText(dir + "/f.xyz", "1e81,2,3\n4,5,6\n7,-1e300,9\n");
  PointCloud c;
  CloudLoadStats st;
  ASSERT_TRUE(loadCloudFile(dir + "/f.xyz", &c, &st).ok());
  ASSERT_EQ(c.points.size(), 1u);
  EXPECT_EQ(c.points[0], Point3f(4, 5, 6));
  EXPECT_EQ(st.non_finite_dropped, 2u);
  namespace fs = std::filesystem;
  int files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(PLANEMAP_SOURCE_DIR) / "fuzz" / "regressions" / "cloud_reader")) {
    PointCloud k;
    CloudLoadStats ks;
    const Status s = loadCloudFile(e.path().string(), &k, &ks);
    for (const Point3f& p : k.points) EXPECT_TRUE(p.allFinite()) << e.path();
    EXPECT_TRUE(s.ok() || k.points.empty()) << e.path();
    ++files;
  }
  EXPECT_GE(files, 1);
}

TEST(CloudIo, RefusesAnOutputThatIsAnInput) {
  namespace fs = std::filesystem;
  const std::string dir = testing::scratchDir("cloud_io_output");
  writeText(dir + "/a.pcd", "x");
  EXPECT_EQ(checkOutputNotInput({dir + "/a.pcd"}, dir + "/a.pcd").code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(checkOutputNotInput({dir + "/a.pcd"}, dir + "/./sub/../a.pcd").ok());  // weakly canonical
  fs::create_hard_link(dir + "/a.pcd", dir + "/hard.pmap");
  EXPECT_FALSE(checkOutputNotInput({dir + "/b.pcd", dir + "/a.pcd"}, dir + "/hard.pmap").ok());  // the same file
  fs::create_symlink(dir + "/a.pcd", dir + "/soft.pmap");
  EXPECT_FALSE(checkOutputNotInput({dir + "/a.pcd"}, dir + "/soft.pmap").ok());
  EXPECT_TRUE(checkOutputNotInput({dir + "/a.pcd"}, dir + "/a.pmap").ok());
  const Status s = checkOutputNotInput({dir + "/a.pcd"}, dir + "/a.pcd");
  EXPECT_NE(s.message().find("refusing to overwrite an input cloud"), std::string::npos) << s.message();
}

TEST(CloudIo, AgreesWithPclOnRealFiles) {
  for (const char* name : {"entrance_stairs.pcd", "room_scan.pcd", "stairs_heightmap.pcd"}) {
    REQUIRE_SHARED_DATA(name);
    pcl::PointCloud<pcl::PointXYZ> ref;
    ASSERT_EQ(pcl::io::loadPCDFile(dataFile(name), ref), 0) << name;
    PointCloud c;
    CloudLoadStats st;
    ASSERT_TRUE(loadCloudFile(dataFile(name), &c, &st).ok()) << name;
    std::size_t finite = 0;
    for (const auto& p : ref.points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      ASSERT_LT(finite, c.points.size());
      ASSERT_EQ(c.points[finite], Point3f(p.x, p.y, p.z)) << name << " point " << finite;
      ++finite;
    }
    EXPECT_EQ(finite, c.points.size()) << name;
    EXPECT_EQ(st.points_read, ref.points.size()) << name;
  }
}

TEST(CloudIo, ReadsTheWidthZeroHeaderPclRefuses) {
  for (const char* name : {"multilayer_scene20.pcd", "spiral_ramps.pcd"}) {
    REQUIRE_SHARED_DATA(name);
    pcl::PointCloud<pcl::PointXYZ> ref;
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    EXPECT_NE(pcl::io::loadPCDFile(dataFile(name), ref), 0) << "PCL now reads " << name;
    PointCloud c;
    CloudLoadStats st;
    ASSERT_TRUE(loadCloudFile(dataFile(name), &c, &st).ok()) << name;
    EXPECT_EQ(st.points_read, std::string(name) == "multilayer_scene20.pcd" ? 72100u : 231885u);
  }
}

TEST(CloudIo, Sha256MatchesKnownDigests) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex(std::string(1000, 'a')), "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
}

}  // namespace
}  // namespace planemap::compiler
