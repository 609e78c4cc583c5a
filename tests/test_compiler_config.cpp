// The compiler's YAML adapter: documented parameters, refusals that name the key, round trip.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "planemap/compiler/config_yaml.hpp"

namespace planemap::compiler {
namespace {

TEST(CompilerConfig, EveryParameterIsDocumentedWithItsDefault) {
  std::ifstream in(std::string(PLANEMAP_SOURCE_DIR) + "/docs/parameters.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  ASSERT_FALSE(doc.empty()) << "docs/parameters.md is missing";
  for (const ParameterInfo& p : compilerParameters()) {
    const std::string row = "| `" + p.key + "` | " + p.default_value + " |";
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/parameters.md lacks the row starting " << row;
  }
}

TEST(CompilerConfig, RefusesBadValuesNamingTheKey) {
  CompilerConfig c;
  Status s = applyConfigOverride("grid.resolution_m=-1", &c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("grid.resolution_m"), std::string::npos);
  s = applyConfigOverride("grid.resolution_m=abc", &c);
  EXPECT_NE(s.message().find("not a number"), std::string::npos);
  s = applyConfigOverride("no.such_key=1", &c);
  EXPECT_NE(s.message().find("unknown config key 'no.such_key'"), std::string::npos);
  s = applyConfigOverride("segment.neighbours=5.5", &c);
  EXPECT_NE(s.message().find("whole number"), std::string::npos);
  s = applyConfigYaml("preanalyse:\n  voxel_size_m: 0\n", "cfg.yaml", &c);
  EXPECT_NE(s.message().find("cfg.yaml: config preanalyse.voxel_size_m"), std::string::npos) << s.message();
  s = applyConfigYaml("preanalyse:\n  voxel_sise_m: 0.1\n", "cfg.yaml", &c);
  EXPECT_NE(s.message().find("unknown key 'preanalyse.voxel_sise_m'"), std::string::npos) << s.message();
  s = applyConfigYaml("preanalyse: [1, 2\n", "cfg.yaml", &c);
  EXPECT_EQ(s.code(), StatusCode::kBadFormat);
  EXPECT_DOUBLE_EQ(c.grid.resolution_m, CompilerConfig{}.grid.resolution_m);  // nothing applied
}

// A refusal that quotes the input stays one line: a key holding a line break (YAML's "\n"
// escape) or a control character, and yaml-cpp's own excerpt of bad input (found by
// fuzz_config_yaml: fuzz/regressions/config_yaml/), show them as \xNN.
TEST(CompilerConfig, RefusalsQuotingTheInputStayOneLine) {
  CompilerConfig c;
  Status s = applyConfigYaml("grid:\n  \"resolution\\n_m\": 0.1\n", "a.yaml", &c);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("resolution\\x0a_m"), std::string::npos) << s.message();
  std::ifstream in(std::string(PLANEMAP_SOURCE_DIR) + "/fuzz/regressions/config_yaml/yaml_error_quotes_a_line_break",
                   std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  ASSERT_GT(bytes.str().size(), 1u);
  // (found on the planner's adapter, first byte odd; both adapters share the fix)
  s = applyConfigYaml(bytes.str().substr(1), "b.yaml", &c);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
}

TEST(CompilerConfig, YamlRoundTrip) {
  CompilerConfig a;
  ASSERT_TRUE(applyConfigOverride("grid.resolution_m=0.07", &a).ok());
  ASSERT_TRUE(applyConfigOverride("segment.neighbours=25", &a).ok());
  ASSERT_TRUE(applyConfigOverride("frame_id=building_7", &a).ok());
  CompilerConfig b;
  ASSERT_TRUE(applyConfigYaml(configToYaml(a), "roundtrip", &b).ok());
  EXPECT_EQ(configToYaml(a), configToYaml(b));
  EXPECT_DOUBLE_EQ(b.grid.resolution_m, 0.07);
  EXPECT_EQ(b.segment.neighbours, 25);
  EXPECT_EQ(b.frame_id, "building_7");
}

}  // namespace
}  // namespace planemap::compiler
