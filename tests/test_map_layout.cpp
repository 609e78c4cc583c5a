// The machine-readable layout parses, and the human spec documents every entry of it.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "planemap/common/map_layout.hpp"

namespace planemap {
namespace {

std::string readSpec() {
  std::ifstream in(std::string(PLANEMAP_SOURCE_DIR) + "/schemas/pmap_v1.md");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(MapLayout, ShippedLayoutParses) {
  const auto& layout = mapLayoutV1();
  EXPECT_GT(layout.size(), 20u);
  int datasets = 0;
  std::vector<std::string> optional;
  for (const LayoutEntry& e : layout) {
    datasets += e.kind == LayoutKind::kDataset ? 1 : 0;
    if (e.optional) optional.push_back(e.kind == LayoutKind::kAttribute ? e.path + ":" + e.name : e.path);
  }
  EXPECT_EQ(datasets, 13);
  // What formats 1.1 and 1.2 added, and only that, may be absent (a 1.0 file has none of it).
  EXPECT_EQ(optional, (std::vector<std::string>{"/:up", "/:content_sha256", "/connections/status"}));
}

TEST(MapLayout, SpecDocumentsEveryEntryWithItsDtypeAndShape) {
  const std::string spec = readSpec();
  ASSERT_FALSE(spec.empty()) << "schemas/pmap_v1.md is missing";
  for (const LayoutEntry& e : mapLayoutV1()) {
    const std::string path = e.kind == LayoutKind::kAttribute ? e.path + ":" + e.name : e.path;
    const std::string cell = "| `" + path + "` |";
    const auto at = spec.find(cell);
    ASSERT_NE(at, std::string::npos) << "pmap_v1.md has no table row for " << path;
    const std::string row = spec.substr(at, spec.find('\n', at) - at);
    EXPECT_NE(row.find(std::string("| ") + toString(e.dtype) + " |"), std::string::npos)
        << "row for " << path << " lacks dtype " << toString(e.dtype) << ": " << row;
    if (!e.scalar) {
      std::string shape = "[";
      for (std::size_t k = 0; k < e.shape.size(); ++k) shape += (k ? ", " : "") + e.shape[k];
      shape += "]";
      EXPECT_NE(row.find(shape), std::string::npos) << "row for " << path << " lacks shape " << shape;
    }
  }
}

TEST(MapLayout, RefusesMalformedLayouts) {
  std::vector<LayoutEntry> entries;
  EXPECT_EQ(parseLayout("dataset /a float64\n", &entries).code(), StatusCode::kBadFormat);
  EXPECT_EQ(parseLayout("dataset /a float65 [2] m world\n", &entries).code(), StatusCode::kBadFormat);
  EXPECT_EQ(parseLayout("dataset /a float64 [2,] m world\n", &entries).code(), StatusCode::kBadFormat);
  EXPECT_EQ(parseLayout("thing /a float64 [2] m world\n", &entries).code(), StatusCode::kBadFormat);
  EXPECT_EQ(parseLayout("attribute /a float64 scalar m -\n", &entries).code(), StatusCode::kBadFormat);
  EXPECT_EQ(parseLayout("group /a float64 - - -\n", &entries).code(), StatusCode::kBadFormat);
  EXPECT_EQ(parseLayout("dataset /a float64 [2] m world sometimes\n", &entries).code(), StatusCode::kBadFormat);
  const Status ok = parseLayout("# c\ndataset /g/a int32 [N,2] - - # note\n", &entries);
  ASSERT_TRUE(ok.ok()) << ok.toString();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].shape, (std::vector<std::string>{"N", "2"}));
}

}  // namespace
}  // namespace planemap
