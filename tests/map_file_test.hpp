#pragma once
// A gtest fixture for the tests that edit map files with the HDF5 C API: each test gets its
// own scratch folder holding a freshly written test map.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <string>
#include <utility>

#include "planemap/common/map_io.hpp"
#include "test_support.hpp"

namespace planemap::testing {

class MapFileTest : public ::testing::Test {
 protected:
  /// `prefix` keeps the scratch folders of one suite apart from another's.
  explicit MapFileTest(std::string prefix = "") : prefix_(std::move(prefix)) {}

  void SetUp() override {
    dir_ = scratchDir(prefix_ + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    path_ = dir_ + "/map.pmap";
    ASSERT_TRUE(writeMap(makeTestMap(), path_).ok());
  }

  /// Opens the map for editing with the HDF5 C API.
  hid_t openForEdit() {
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(f, 0);
    return f;
  }

  std::string dir_, path_;

 private:
  std::string prefix_;
};

}  // namespace planemap::testing
