// Hostile map files (issue 16): each written with the HDF5 C API the way an attacker would,
// and each refused by readMap with a Status naming the dataset and the rule, without a crash,
// a hang, a read of another file or an allocation sized from the file's claims.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "planemap/common/map_io.hpp"
#include "map_file_test.hpp"
#include "test_support.hpp"

namespace planemap {
namespace {

namespace fs = std::filesystem;
using testing::makeTestMap;

class MapHostileTest : public testing::MapFileTest {
 protected:
  MapHostileTest() : MapFileTest("hostile_") {}

  /// Replaces attribute `name` of object `obj` by one of `type` over `space` holding `data`.
  void replaceAttribute(const std::string& obj, const std::string& name, hid_t type, hid_t space, const void* data) {
    const hid_t f = openForEdit();
    const hid_t o = H5Oopen(f, obj.c_str(), H5P_DEFAULT);
    ASSERT_GE(o, 0);
    if (H5Aexists(o, name.c_str()) > 0) {
      ASSERT_GE(H5Adelete(o, name.c_str()), 0);
    }
    const hid_t a = H5Acreate2(o, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(a, 0);
    ASSERT_GE(H5Awrite(a, type, data), 0);
    H5Aclose(a);
    H5Oclose(o);
    H5Fclose(f);
  }

  void setIntAttribute(const std::string& obj, const std::string& name, int value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    replaceAttribute(obj, name, H5T_STD_I32LE, space, &value);
    H5Sclose(space);
  }

  void setStringAttribute(const std::string& obj, const std::string& name, const std::string& value) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size() + 1);
    const hid_t space = H5Screate(H5S_SCALAR);
    replaceAttribute(obj, name, type, space, value.c_str());
    H5Sclose(space);
    H5Tclose(type);
  }

  /// Replaces dataset `name` by one made with `dcpl` (written from `data` unless null).
  void replaceDataset(const std::string& name, hid_t type, std::vector<hsize_t> dims, hid_t dcpl, const void* data) {
    const hid_t f = openForEdit();
    ASSERT_GE(H5Ldelete(f, name.c_str(), H5P_DEFAULT), 0);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t ds = H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    if (data) {
      ASSERT_GE(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
    }
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
  }

  /// Writes a small HDF5 file holding one float32 dataset /esdf of the given shape.
  std::string writeOtherFile(const std::string& name, hsize_t rows, hsize_t cols) {
    const std::string other = dir_ + "/" + name;
    const hid_t f = H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[2] = {rows, cols};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t ds = H5Dcreate2(f, "/esdf", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const std::vector<float> values(rows * cols, 0.5f);
    H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
    return other;
  }

  Status load(const MapLimits& limits = {}) {
    Map m;
    return readMap(path_, &m, limits);
  }

  static bool has(const Status& s, const std::string& text) { return s.message().find(text) != std::string::npos; }
};

// The stack buffer overflow of issue 16: /:format as a variable-length string array.
TEST_F(MapHostileTest, RefusesVariableLengthStringArrayFormatBeforeReadingIt) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  const hsize_t n = 3;
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const char* values[3] = {"planemap", "planemap-with-a-very-long-tail-to-overflow-a-buffer", "x"};
  replaceAttribute("/", "format", type, space, values);
  H5Sclose(space);
  H5Tclose(type);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
  EXPECT_TRUE(has(s, "/:format is a variable-length string")) << s.message();
}

TEST_F(MapHostileTest, RefusesStringAttributesOfTheWrongKindOrShape) {
  {  // a scalar variable-length string, on a plane
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hid_t space = H5Screate(H5S_SCALAR);
    const char* value = "floor";
    replaceAttribute("/planes/000001", "kind", type, space, &value);
    H5Sclose(space);
    H5Tclose(type);
    const Status s = load();
    EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
    EXPECT_TRUE(has(s, "/planes/000001:kind is a variable-length string")) << s.message();
  }
  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  {  // a fixed-length string array of 4 (reading it into one string would overflow)
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 9);
    const hsize_t n = 4;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const char values[4][9] = {"planemap", "planemap", "planemap", "planemap"};
    replaceAttribute("/", "format", type, space, values);
    H5Sclose(space);
    H5Tclose(type);
    const Status s = load();
    EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
    EXPECT_TRUE(has(s, "/:format is not a scalar")) << s.message();
  }
  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  {  // an integer where a string belongs
    setIntAttribute("/", "frame_id", 7);
    const Status s = load();
    EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
    EXPECT_TRUE(has(s, "/:frame_id")) << s.message();
  }
}

TEST_F(MapHostileTest, RefusesNumericAttributesOfTheWrongShape) {
  const int rows[2] = {20, 20};
  const hsize_t n = 2;
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  replaceAttribute("/planes/000000", "rows", H5T_STD_I32LE, space, rows);
  H5Sclose(space);
  Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000:rows is not a scalar")) << s.message();
  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  setStringAttribute("/planes/000000", "inclination_rad", "0.0");
  s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000:inclination_rad is not a float")) << s.message();
}

TEST_F(MapHostileTest, RefusesUnitsOtherThanMetres) {
  setStringAttribute("/", "units", "ft");
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_TRUE(has(s, "/:units is 'ft'")) << s.message();
}

// A map whose ESDF is stored in another (readable, well-formed) file must not plan on it.
TEST_F(MapHostileTest, RefusesExternalLinkToAnotherFile) {
  const std::string other = writeOtherFile("other.h5", 20, 40);
  const hid_t f = openForEdit();
  ASSERT_GE(H5Ldelete(f, "/planes/000000/esdf", H5P_DEFAULT), 0);
  ASSERT_GE(H5Lcreate_external(other.c_str(), "/esdf", f, "/planes/000000/esdf", H5P_DEFAULT, H5P_DEFAULT), 0);
  H5Fclose(f);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf is an external link")) << s.message();
}

TEST_F(MapHostileTest, RefusesSoftLinks) {
  const hid_t f = openForEdit();
  ASSERT_GE(H5Ldelete(f, "/graph/edge_cost", H5P_DEFAULT), 0);
  ASSERT_GE(H5Lcreate_soft("/graph/edge_plane", f, "/graph/edge_cost", H5P_DEFAULT, H5P_DEFAULT), 0);
  H5Fclose(f);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_TRUE(has(s, "/graph/edge_cost is a soft link")) << s.message();
}

// External raw storage naming a FIFO hung the loader in open() (issue 16): refused by name
// from the creation properties, before any read, so the FIFO is never opened.
TEST_F(MapHostileTest, RefusesExternalStorageEvenOnAFifoWithoutBlocking) {
  const std::string fifo = dir_ + "/esdf.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_external(dcpl, fifo.c_str(), 0, 20 * 40 * 4), 0);
  replaceDataset("/planes/000000/esdf", H5T_IEEE_F32LE, {20, 40}, dcpl, nullptr);
  H5Pclose(dcpl);
  const auto t0 = std::chrono::steady_clock::now();
  const Status s = load();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf stores its data in 1 external file")) << s.message();
}

TEST_F(MapHostileTest, RefusesExternalStorageInAReadableFile) {
  const std::string raw = dir_ + "/esdf.raw";
  {
    const std::vector<float> values(20 * 40, 0.5f);
    std::ofstream(raw, std::ios::binary).write(reinterpret_cast<const char*>(values.data()), 20 * 40 * 4);
  }
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_external(dcpl, raw.c_str(), 0, 20 * 40 * 4), 0);
  replaceDataset("/planes/000000/esdf", H5T_IEEE_F32LE, {20, 40}, dcpl, nullptr);
  H5Pclose(dcpl);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf stores its data in 1 external file")) << s.message();
}

TEST_F(MapHostileTest, RefusesVirtualDatasets) {
  const std::string other = writeOtherFile("source.h5", 20, 40);
  const hsize_t dims[2] = {20, 40};
  const hid_t vspace = H5Screate_simple(2, dims, nullptr);
  const hid_t sspace = H5Screate_simple(2, dims, nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_virtual(dcpl, vspace, other.c_str(), "/esdf", sspace), 0);
  replaceDataset("/planes/000000/esdf", H5T_IEEE_F32LE, {20, 40}, dcpl, nullptr);
  H5Pclose(dcpl);
  H5Sclose(sspace);
  H5Sclose(vspace);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadFormat) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf is a virtual dataset")) << s.message();
}

// A small file declaring a 20000 x 20000 grid (issue 16: 2 GB and 21 s to validate) is
// refused from its attributes, at once, naming the dataset and the limit.
TEST_F(MapHostileTest, RefusesAHugeDeclaredGridQuickly) {
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  const hsize_t chunk[2] = {64, 64};
  H5Pset_chunk(dcpl, 2, chunk);
  replaceDataset("/planes/000000/states", H5T_STD_U8LE, {20000, 20000}, dcpl, nullptr);
  replaceDataset("/planes/000000/esdf", H5T_IEEE_F32LE, {20000, 20000}, dcpl, nullptr);
  H5Pclose(dcpl);
  setIntAttribute("/planes/000000", "rows", 20000);
  setIntAttribute("/planes/000000", "cols", 20000);
  EXPECT_LT(fs::file_size(path_), 300000u);
  const auto t0 = std::chrono::steady_clock::now();
  const Status s = load();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf: rows x cols = 20000 x 20000")) << s.message();
  EXPECT_TRUE(has(s, "above the limit of 40000000")) << s.message();
  // 1 x (2^31 - 1) too, and a total over all planes.
  setIntAttribute("/planes/000000", "rows", 1);
  setIntAttribute("/planes/000000", "cols", 2147483647);
  EXPECT_EQ(load().code(), StatusCode::kOutOfRange);
  MapLimits small;
  small.max_total_cells = 1000;  // the two planes hold 800 + 840
  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  const Status total = load(small);
  EXPECT_EQ(total.code(), StatusCode::kOutOfRange) << total.toString();
  EXPECT_TRUE(has(total, "/planes/000001/esdf: the planes up to here declare 1640 cells")) << total.message();
}

// Within the limits, but never written: unallocated chunks would read back as fill values.
TEST_F(MapHostileTest, RefusesUnwrittenAndPartlyWrittenGrids) {
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  const hsize_t chunk[2] = {10, 40};
  H5Pset_chunk(dcpl, 2, chunk);
  replaceDataset("/planes/000000/esdf", H5T_IEEE_F32LE, {20, 40}, dcpl, nullptr);
  Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf: its storage was never written")) << s.message();
  // One of the two chunks written.
  ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  replaceDataset("/planes/000000/esdf", H5T_IEEE_F32LE, {20, 40}, dcpl, nullptr);
  {
    const hid_t f = openForEdit();
    const hid_t ds = H5Dopen2(f, "/planes/000000/esdf", H5P_DEFAULT);
    const hid_t fspace = H5Dget_space(ds);
    const hsize_t start[2] = {0, 0}, count[2] = {10, 40};
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t mspace = H5Screate_simple(2, count, nullptr);
    const std::vector<float> values(400, 0.5f);
    ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_FLOAT, mspace, fspace, H5P_DEFAULT, values.data()), 0);
    H5Sclose(mspace);
    H5Sclose(fspace);
    H5Dclose(ds);
    H5Fclose(f);
  }
  s = load();
  EXPECT_EQ(s.code(), StatusCode::kBadShape) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/esdf: part of its storage was never written")) << s.message();
  H5Pclose(dcpl);
}

TEST_F(MapHostileTest, RefusesTablesAboveTheirLimits) {
  MapLimits limits;
  limits.max_vertices = 1;  // the test map has 2
  Status s = load(limits);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/graph/vertex_positions declares 2 rows, above the limit of 1")) << s.message();
  limits = MapLimits{};
  limits.max_planes = 1;
  s = load(limits);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/planes:count is 2")) << s.message();
  limits = MapLimits{};
  limits.max_polygon_vertices = 3;
  s = load(limits);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/planes/000000/polygon declares 4 rows")) << s.message();
  setIntAttribute("/planes", "count", 1000000000);
  s = load();
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
}

TEST_F(MapHostileTest, RefusesValuesOutsideTheirRangeInTheFile) {
  // A vertex at 1e300 (issue 16: NaN in the optimiser, then an out-of-bounds ESDF read).
  Map map = makeTestMap();
  const hid_t f = openForEdit();
  const hid_t ds = H5Dopen2(f, "/graph/vertex_positions", H5P_DEFAULT);
  const double far[6] = {1e300, 1.0, 0.0, 2.5, 1.5, 0.0};
  ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, far), 0);
  H5Dclose(ds);
  H5Fclose(f);
  const Status s = load();
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_TRUE(has(s, "/graph/vertex_positions row 0 lies")) << s.message();
}

// Every input a fuzz run found crashing or hanging, kept in fuzz/regressions/map_loader/:
// each must come back as a refusal.
TEST(MapFuzzRegressions, EveryKeptInputIsRefused) {
  const fs::path dir = fs::path(PLANEMAP_SOURCE_DIR) / "fuzz" / "regressions" / "map_loader";
  ASSERT_TRUE(fs::is_directory(dir));
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    Map m;
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = readMap(e.path().string(), &m);
    EXPECT_FALSE(s.ok()) << e.path();
    EXPECT_NE(s.message().find(e.path().filename().string()), std::string::npos) << s.message();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << e.path();
    ++files;
  }
  EXPECT_GE(files, 1);
}

}  // namespace
}  // namespace planemap
