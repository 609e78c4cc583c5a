// Map file round trip, and every refusal the loader promises, each produced from a real
// edited, corrupted or truncated file.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>
#include <fstream>

#include "planemap/common/map_io.hpp"
#include "map_file_test.hpp"
#include "test_support.hpp"

namespace planemap {
namespace {

namespace fs = std::filesystem;
using testing::makeTestMap;

class MapIoTest : public testing::MapFileTest {
 protected:

  /// Replaces a dataset by one of the given type, shape and contents (no filters).
  void replaceDataset(const std::string& name, hid_t type, std::vector<hsize_t> dims, const void* data) {
    const hid_t f = openForEdit();
    ASSERT_GE(H5Ldelete(f, name.c_str(), H5P_DEFAULT), 0);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t ds = H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    ASSERT_GE(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
  }

  Status load() {
    Map m;
    return readMap(path_, &m);
  }
};

void expectMapsEqual(const Map& a, const Map& b) {
  EXPECT_EQ(a.meta.frame_id, b.meta.frame_id);
  EXPECT_EQ(a.meta.compiler_version, b.meta.compiler_version);
  EXPECT_EQ(a.meta.input_sha256, b.meta.input_sha256);
  EXPECT_EQ(a.meta.config_yaml, b.meta.config_yaml);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (std::size_t i = 0; i < a.planes.size(); ++i) {
    const Plane& p = a.planes[i];
    const Plane& q = b.planes[i];
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.kind, q.kind);
    EXPECT_DOUBLE_EQ(p.inclination_rad, q.inclination_rad);
    EXPECT_TRUE(p.world_from_plane.matrix() == q.world_from_plane.matrix());
    ASSERT_EQ(p.polygon.size(), q.polygon.size());
    for (std::size_t k = 0; k < p.polygon.size(); ++k) EXPECT_TRUE(p.polygon[k] == q.polygon[k]);
    EXPECT_TRUE(p.grid.origin_m == q.grid.origin_m);
    EXPECT_EQ(p.grid.resolution_m, q.grid.resolution_m);
    EXPECT_EQ(p.grid.rows, q.grid.rows);
    EXPECT_EQ(p.grid.cols, q.grid.cols);
    EXPECT_EQ(p.grid.states, q.grid.states);
    EXPECT_EQ(p.grid.esdf_m, q.grid.esdf_m);
  }
  ASSERT_EQ(a.connections.size(), b.connections.size());
  for (std::size_t i = 0; i < a.connections.size(); ++i) {
    EXPECT_EQ(a.connections[i].plane_a, b.connections[i].plane_a);
    EXPECT_EQ(a.connections[i].plane_b, b.connections[i].plane_b);
    EXPECT_TRUE(a.connections[i].endpoint0 == b.connections[i].endpoint0);
    EXPECT_TRUE(a.connections[i].endpoint1 == b.connections[i].endpoint1);
  }
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_EQ(a.vertices[i].connection, b.vertices[i].connection);
    EXPECT_TRUE(a.vertices[i].position == b.vertices[i].position);
  }
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    EXPECT_EQ(a.edges[i].vertex_a, b.edges[i].vertex_a);
    EXPECT_EQ(a.edges[i].vertex_b, b.edges[i].vertex_b);
    EXPECT_EQ(a.edges[i].plane, b.edges[i].plane);
    EXPECT_EQ(a.edges[i].cost_m, b.edges[i].cost_m);
  }
}

TEST_F(MapIoTest, RoundTripIsExact) {
  Map loaded;
  const Status s = readMap(path_, &loaded);
  ASSERT_TRUE(s.ok()) << s.toString();
  expectMapsEqual(makeTestMap(), loaded);
}

TEST_F(MapIoTest, EmptyTablesRoundTrip) {
  Map map = makeTestMap();
  map.connections.clear();
  map.vertices.clear();
  map.edges.clear();
  ASSERT_TRUE(writeMap(map, path_).ok());
  Map loaded;
  ASSERT_TRUE(readMap(path_, &loaded).ok());
  expectMapsEqual(map, loaded);
}

TEST_F(MapIoTest, SameMapGivesSameBytes) {
  const std::string second = dir_ + "/again.pmap";
  // A second later: no object header (the root group's included) stores a time.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  ASSERT_TRUE(writeMap(makeTestMap(), second).ok());
  EXPECT_EQ(testing::readFile(path_), testing::readFile(second));
}

TEST_F(MapIoTest, WriteIsAtomicAndRefusesInvalidMaps) {
  Map bad = makeTestMap();
  bad.edges[0].vertex_b = 7;
  const std::string target = dir_ + "/bad.pmap";
  const Status s = writeMap(bad, target);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(fs::exists(target));
  // Nothing but the one good map is left in the folder: no temporary files.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);
  const Status nodir = writeMap(makeTestMap(), dir_ + "/no/such/dir/map.pmap");
  EXPECT_EQ(nodir.code(), StatusCode::kIoError);
  EXPECT_NE(nodir.message().find("does not exist"), std::string::npos);
}

// A writer killed mid-write leaves map.pmap.tmp<PID>; the next write of that map removes it
// once that process is gone, and leaves a live writer's file alone.
TEST_F(MapIoTest, WriteRemovesTemporariesOfKilledWriters) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // gone: its pid names no process now
  const std::string stale = path_ + ".tmp" + std::to_string(child);
  const std::string live = path_ + ".tmp" + std::to_string(::getppid());
  std::ofstream(stale) << "half a map";
  std::ofstream(live) << "another writer's";
  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  fs::remove(live);
}

TEST_F(MapIoTest, CompressionKeepsGridsSmall) {
  // 2 planes of 800 cells: 2 * 800 * 5 bytes raw; shuffle + deflate must beat that.
  MapFileSizes sizes;
  ASSERT_TRUE(mapFileSizes(path_, &sizes).ok());
  EXPECT_GT(sizes.planes, 0u);
  EXPECT_LT(sizes.planes, 2u * 820u * 5u);
  EXPECT_GT(sizes.total, sizes.planes + sizes.connections + sizes.graph);
}

TEST_F(MapIoTest, RefusesMissingFile) {
  Map m;
  const Status s = readMap(dir_ + "/absent.pmap", &m);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("absent.pmap"), std::string::npos);
}

TEST_F(MapIoTest, RefusesNonHdf5File) {
  std::ofstream(path_) << "this is not a map\n";
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_NE(s.message().find("not an HDF5 file"), std::string::npos);
}

// Format 1.1 records up and why each line is or is not joined; a 1.0 file (neither) still
// loads, z-up and every line joined.
TEST_F(MapIoTest, FormatOneOneFieldsRoundTripAndOlderFilesLoad) {
  Map map = makeTestMap();
  map.meta.up = Vec3(0.03, -0.02, 1.0).normalized();
  // Inclinations are measured from up (validateMap checks them against the normals).
  for (Plane& p : map.planes) p.inclination_rad = std::acos(std::abs(p.normal().dot(map.meta.up)));
  map.connections[0].status = JoinStatus::kBlocked;
  ASSERT_TRUE(writeMap(map, path_).ok());
  Map loaded;
  ASSERT_TRUE(readMap(path_, &loaded).ok());
  EXPECT_EQ(loaded.meta.up, map.meta.up);
  EXPECT_EQ(loaded.connections[0].status, JoinStatus::kBlocked);
  // A 1.0 file has no up: its inclinations are from world z, as the test map's.
  Map z_up = makeTestMap();
  z_up.connections[0].status = JoinStatus::kBlocked;
  ASSERT_TRUE(writeMap(z_up, path_).ok());
  const hid_t f = openForEdit();
  ASSERT_GE(H5Adelete(f, "up"), 0);
  ASSERT_GE(H5Adelete(f, "content_sha256"), 0);  // 1.2's
  ASSERT_GE(H5Ldelete(f, "/connections/status", H5P_DEFAULT), 0);
  const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
  const int version[2] = {1, 0};
  H5Awrite(a, H5T_NATIVE_INT, version);
  H5Aclose(a);
  H5Fclose(f);
  const Status s = readMap(path_, &loaded);
  ASSERT_TRUE(s.ok()) << s.toString();
  EXPECT_EQ(loaded.meta.up, Vec3::UnitZ());
  EXPECT_EQ(loaded.connections[0].status, JoinStatus::kJoined);
  map.connections[0].status = static_cast<JoinStatus>(9);
  EXPECT_EQ(writeMap(map, path_).code(), StatusCode::kOutOfRange);  // no such status
  map.connections[0].status = JoinStatus::kJoined;
  map.meta.up = Vec3(0.5, 0.0, 0.5);
  EXPECT_EQ(writeMap(map, path_).code(), StatusCode::kOutOfRange);  // not a unit vector
}

TEST_F(MapIoTest, RefusesTruncatedFile) {
  fs::resize_file(path_, fs::file_size(path_) / 2);
  const Status s = load();
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(s.code() == StatusCode::kBadFormat || s.code() == StatusCode::kIoError) << s.toString();
  EXPECT_NE(s.message().find("map.pmap"), std::string::npos);
}

TEST_F(MapIoTest, RefusesWrongFormatTag) {
  const hid_t f = openForEdit();
  ASSERT_GE(H5Adelete(f, "format"), 0);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 6);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(f, "format", type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, "other");
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
  H5Fclose(f);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat);
  EXPECT_NE(s.message().find("/:format"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesUnknownMajorVersion) {
  const hid_t f = openForEdit();
  const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
  const int version[2] = {2, 0};
  H5Awrite(a, H5T_NATIVE_INT, version);
  H5Aclose(a);
  H5Fclose(f);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kUnsupportedVersion);
  EXPECT_NE(s.message().find("2.0"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesChecksumFailure) {
  // Find the first chunk of the floor's ESDF in the file and flip one of its bytes.
  haddr_t offset = 0;
  hsize_t chunk_bytes = 0;
  {
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "/planes/000000/esdf", H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    hsize_t chunk_offset[2];
    unsigned filter_mask = 0;
    ASSERT_GE(H5Dget_chunk_info(ds, space, 0, chunk_offset, &filter_mask, &offset, &chunk_bytes), 0);
    // HDF5 addresses count from the end of the userblock (the signature block of 1.3).
    hsize_t userblock = 0;
    const hid_t fcpl = H5Fget_create_plist(f);
    ASSERT_GE(H5Pget_userblock(fcpl, &userblock), 0);
    H5Pclose(fcpl);
    offset += userblock;
    H5Sclose(space);
    H5Dclose(ds);
    H5Fclose(f);
  }
  ASSERT_GT(chunk_bytes, 8u);
  std::fstream io(path_, std::ios::in | std::ios::out | std::ios::binary);
  io.seekg(static_cast<std::streamoff>(offset + chunk_bytes / 2));
  char byte = 0;
  io.read(&byte, 1);
  byte = static_cast<char>(byte ^ 0x5a);
  io.seekp(static_cast<std::streamoff>(offset + chunk_bytes / 2));
  io.write(&byte, 1);
  io.close();
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kChecksumFailed) << s.toString();
  EXPECT_NE(s.message().find("/planes/000000/esdf"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesMissingDataset) {
  const hid_t f = openForEdit();
  ASSERT_GE(H5Ldelete(f, "/graph/edge_cost", H5P_DEFAULT), 0);
  H5Fclose(f);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kMissingData);
  EXPECT_NE(s.message().find("/graph/edge_cost"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesWrongShape) {
  const std::vector<double> poly(12, 0.5);
  replaceDataset("/planes/000001/polygon", H5T_IEEE_F64LE, {4, 3}, poly.data());
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape);
  EXPECT_NE(s.message().find("/planes/000001/polygon"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesGridThatDisagreesWithRowsAndCols) {
  const std::vector<std::uint8_t> states(20 * 41, 1);
  replaceDataset("/planes/000000/states", H5T_STD_U8LE, {20, 41}, states.data());
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape);
  EXPECT_NE(s.message().find("cols = 40"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesWrongDtype) {
  const std::vector<float> states(20 * 40, 1.0f);
  replaceDataset("/planes/000000/states", H5T_IEEE_F32LE, {20, 40}, states.data());
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape);
  EXPECT_NE(s.message().find("/planes/000000/states has dtype float32, expected uint8"), std::string::npos)
      << s.message();
}

TEST_F(MapIoTest, RefusesIndexOutOfRange) {
  const int pairs[2] = {0, 9};
  replaceDataset("/connections/planes", H5T_STD_I32LE, {1, 2}, pairs);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_NE(s.message().find("/connections/planes"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesNonFiniteValue) {
  std::vector<float> esdf(21 * 40, 1.0f);
  esdf[17] = std::nanf("");
  replaceDataset("/planes/000001/esdf", H5T_IEEE_F32LE, {21, 40}, esdf.data());
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kNonFinite);
  EXPECT_NE(s.message().find("/planes/000001/esdf"), std::string::npos) << s.message();
}

TEST_F(MapIoTest, RefusesUnknownCellState) {
  std::vector<std::uint8_t> states(20 * 40, 1);
  states[3] = 9;
  replaceDataset("/planes/000000/states", H5T_STD_U8LE, {20, 40}, states.data());
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace planemap
