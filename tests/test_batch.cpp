// planemapc batch's logic without compiling anything: the manifest, the sort and the shards,
// the cache rule, the storey checks on a map built by hand, the summaries and their merge.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

#include "batch_checks.hpp"
#include "batch_manifest.hpp"
#include "batch_run.hpp"
#include "batch_summary.hpp"
#include "planemap/compiler/config_yaml.hpp"

namespace planemap::compiler {
namespace {

namespace fs = std::filesystem;

std::vector<BatchEntry> parse(const std::string& yaml, Status* status, const BatchSourceOptions& options = {}) {
  std::vector<BatchEntry> entries;
  *status = parseBatchManifest(yaml, "m.yaml", "/data/ci", options, &entries);
  return entries;
}

TEST(BatchManifest, ResolvesPathsAndAppliesDefaultsThenTheCommandLine) {
  Status s;
  BatchSourceOptions cli;
  cli.sets = {"grid.resolution_m=0.2"};
  cli.checks = {"storey 0 reaches storey 1"};
  const auto entries = parse(R"(
output_dir: maps
config: common.yaml
set: [robot.max_slope_deg=30]
entries:
  - name: hq
    inputs: [scans/a.pcd, /abs/b.ply]
    set: robot.height_m=0.5
    checks: [storey 1 does not reach storey 2]
  - name: annex
    input: annex.xyz
    output: out/annex.pmap
    config: annex.yaml
)", &s, cli);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(entries.size(), 2u);
  const BatchEntry& hq = entries[0];
  EXPECT_EQ(hq.inputs, (std::vector<std::string>{"/data/ci/scans/a.pcd", "/abs/b.ply"}));
  EXPECT_EQ(hq.output, "/data/ci/maps/hq.pmap");
  EXPECT_EQ(hq.config_file, "/data/ci/common.yaml");
  // The manifest's, the entry's, then --set (which wins).
  EXPECT_EQ(hq.sets, (std::vector<std::string>{"robot.max_slope_deg=30", "robot.height_m=0.5", "grid.resolution_m=0.2"}));
  EXPECT_EQ(hq.checks, (std::vector<std::string>{"storey 1 does not reach storey 2", "storey 0 reaches storey 1"}));
  EXPECT_EQ(entries[1].output, "/data/ci/out/annex.pmap");
  EXPECT_EQ(entries[1].config_file, "/data/ci/annex.yaml");
  EXPECT_EQ(entries[1].inputs, (std::vector<std::string>{"/data/ci/annex.xyz"}));
}

TEST(BatchManifest, CommandLineOutputDirAndConfigApplyWhereTheManifestNamesNone) {
  Status s;
  BatchSourceOptions cli;
  cli.output_dir = "here";
  cli.config_file = "cli.yaml";
  const auto entries = parse("output_dir: maps\nentries:\n  - {name: a, input: a.pcd}\n", &s, cli);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(entries.at(0).output, "here/a.pmap");  // --output-dir wins over the manifest's
  EXPECT_EQ(entries.at(0).config_file, "cli.yaml");
}

TEST(BatchManifest, RefusesMistakesNamingThem) {
  struct Case {
    std::string yaml, text;
  };
  const std::vector<Case> cases = {
      {"entries:\n  - {name: a, input: a.pcd, ouput: x.pmap}\n", "unknown key 'ouput'"},
      {"entrys: []\n", "unknown key 'entrys'"},
      {"entries:\n  - {input: a.pcd, output: a.pmap}\n", "entry 1 has no name"},
      {"entries:\n  - {name: a, output: a.pmap}\n", "('a') has no input"},
      {"entries:\n  - {name: a, input: a.pcd}\n", "has no output: give it one or pass --output-dir"},
      {"entries:\n  - {name: a/b, input: a.pcd, output: a.pmap}\n", "has a '/'"},
      {"entries:\n  - {name: a, input: [], output: a.pmap}\n", "empty list of inputs"},
      {"entries:\n  - {name: a, input: {x: 1}, output: a.pmap}\n", "must be a text or a list of texts"},
      {"entries: [\n", "not valid YAML"},
      {"- a\n- b\n", "a manifest is a YAML map"},
  };
  for (const Case& c : cases) {
    Status s;
    parse(c.yaml, &s);
    EXPECT_FALSE(s.ok()) << c.yaml;
    EXPECT_NE(s.message().find(c.text), std::string::npos) << s.message();
    EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
    EXPECT_EQ(s.message().rfind("m.yaml: ", 0), 0u) << s.message();
  }
}

TEST(BatchManifest, SortsAndRefusesRepeatedNamesAndOutputs) {
  std::vector<BatchEntry> e = {{"b", {"b.pcd"}, "maps/b.pmap", "", {}, {}}, {"a", {"a.pcd"}, "maps/a.pmap", "", {}, {}}};
  ASSERT_TRUE(finishBatchEntries(&e).ok());
  EXPECT_EQ(e[0].name, "a");
  e.push_back({"a", {"c.pcd"}, "maps/c.pmap", "", {}, {}});
  Status s = finishBatchEntries(&e);
  EXPECT_NE(s.message().find("two entries are named 'a'"), std::string::npos) << s.message();
  for (BatchEntry& x : e) {
    if (x.inputs[0] != "c.pcd") continue;
    x.name = "c";
    x.output = "maps/./b.pmap";  // another spelling of b's output
  }
  s = finishBatchEntries(&e);
  EXPECT_NE(s.message().find("both write"), std::string::npos) << s.message();
  for (BatchEntry& x : e) {
    if (x.name == "c") x.output = "./a.pcd";  // over a's scan
  }
  s = finishBatchEntries(&e);
  EXPECT_NE(s.message().find("the entry 'c' would write its map over './a.pcd', an input of 'a'"), std::string::npos) << s.message();
}

TEST(BatchManifest, AFolderGivesAnEntryPerScan) {
  const fs::path dir = fs::temp_directory_path() / ("planemap_batch_folder_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* f : {"b.pcd", "a.ply", "c.XYZ", "notes.txt", "README.md"}) std::ofstream(dir / f) << "x";
  BatchSourceOptions options;
  std::vector<BatchEntry> entries;
  Status s = loadBatchSource(dir.string(), options, &entries);
  EXPECT_NE(s.message().find("needs --output-dir"), std::string::npos) << s.message();
  options.output_dir = "maps";
  s = loadBatchSource(dir.string(), options, &entries);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_TRUE(finishBatchEntries(&entries).ok());
  ASSERT_EQ(entries.size(), 3u);  // .txt and .md are not scans
  EXPECT_EQ(entries[0].name, "a");
  EXPECT_EQ(entries[0].output, "maps/a.pmap");
  EXPECT_EQ(entries[2].inputs, (std::vector<std::string>{(dir / "c.XYZ").string()}));
  fs::remove_all(dir);
}

TEST(BatchShard, ParsesIOverNAndRefusesTheRest) {
  BatchShard sh;
  ASSERT_TRUE(parseBatchShard("2/3", &sh).ok());
  EXPECT_EQ(sh.index, 2);
  EXPECT_EQ(sh.count, 3);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/2", "1/2/3", ""}) {
    const Status s = parseBatchShard(bad, &sh);
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.message().find("e.g. --shard 1/4"), std::string::npos) << s.message();
  }
}

TEST(BatchShard, ShardsPartitionTheSortedEntries) {
  std::vector<BatchEntry> all;
  for (int i = 0; i < 11; ++i) all.push_back({"e" + std::to_string(100 + i), {}, "", "", {}, {}});
  for (int n = 1; n <= 5; ++n) {
    std::multiset<std::string> names;
    std::size_t smallest = all.size(), largest = 0;
    for (int i = 1; i <= n; ++i) {
      const auto part = selectBatchShard(all, {i, n});
      smallest = std::min(smallest, part.size());
      largest = std::max(largest, part.size());
      for (const BatchEntry& e : part) names.insert(e.name);
    }
    EXPECT_EQ(names.size(), all.size()) << n;
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), all.size()) << "an entry in two shards of " << n;
    EXPECT_LE(largest - smallest, 1u) << n;
  }
  EXPECT_EQ(selectBatchShard(all, {2, 4}).at(1).name, "e105");  // the 2nd, 6th, 10th
}

TEST(BatchCache, AMapIsUpToDateOnlyForTheSameInputsConfigAndCompiler) {
  CompilerConfig config;
  const BatchCacheKey key = batchCacheKey({"aa", "bb"}, config);
  MapMetadata meta;
  meta.input_sha256 = {"aa", "bb"};
  meta.config_yaml = configToYaml(config);
  meta.compiler_version = key.compiler_version;
  EXPECT_EQ(batchStaleReason(meta, key), "");
  MapMetadata m = meta;
  m.input_sha256 = {"bb", "aa"};  // the same files in another order merge to the same cloud, but the map says otherwise
  EXPECT_EQ(batchStaleReason(m, key), "the inputs changed");
  m = meta;
  m.input_sha256.pop_back();
  EXPECT_EQ(batchStaleReason(m, key), "the inputs changed");
  CompilerConfig other = config;
  ASSERT_TRUE(applyConfigOverride("grid.resolution_m=0.05", &other).ok());
  EXPECT_EQ(batchStaleReason(meta, batchCacheKey({"aa", "bb"}, other)), "the config changed");
  m = meta;
  m.compiler_version = "planemapc 0.0.1";
  EXPECT_NE(batchStaleReason(m, key).find("built by planemapc 0.0.1"), std::string::npos);
}

TEST(BatchCache, EntryConfigIsDefaultsThenFileThenSets) {
  const fs::path file = fs::temp_directory_path() / ("planemap_batch_config_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << "grid:\n  resolution_m: 0.05\nrobot:\n  height_m: 0.4\n";
  BatchEntry e{"a", {}, "", file.string(), {"grid.resolution_m=0.2"}, {}};
  CompilerConfig c;
  ASSERT_TRUE(batchEntryConfig(e, &c).ok());
  EXPECT_DOUBLE_EQ(c.grid.resolution_m, 0.2);
  EXPECT_DOUBLE_EQ(c.robot.height_m, 0.4);
  e.sets = {"grid.resolution_mm=1"};
  EXPECT_NE(batchEntryConfig(e, &c).message().find("grid.resolution_mm"), std::string::npos);
  fs::remove(file);
  e.sets.clear();
  EXPECT_NE(batchEntryConfig(e, &c).message().find("cannot read config file"), std::string::npos);
}

/// A floor of `side_m` x `side_m` Safe cells at height z.
Plane floorAt(double z, double side_m) {
  Plane p;
  p.world_from_plane.translation() = Vec3(0, 0, z);
  p.grid.resolution_m = 0.5;
  p.grid.rows = p.grid.cols = static_cast<int>(side_m / 0.5);
  p.grid.states.assign(p.grid.size(), static_cast<std::uint8_t>(CellState::kSafe));
  p.grid.esdf_m.assign(p.grid.size(), 1.0f);
  return p;
}

/// Three storeys: floors at 0 m (plane 2, 36 m^2) and 0.3 m (plane 4, 25 m^2); at 3 m (plane 0);
/// at 6 m (plane 3, 36 m^2) and 6.4 m (plane 5, 49 m^2); a 4 m^2 floor at 1 m is on none
/// (plane 1). The graph joins plane 2 to plane 0 and plane 4 to plane 5, nothing else.
Map threeStoreys() {
  Map m;
  m.planes = {floorAt(3, 6), floorAt(1, 2), floorAt(0, 6), floorAt(6, 6), floorAt(0.3, 5), floorAt(6.4, 7)};
  for (std::size_t i = 0; i < m.planes.size(); ++i) m.planes[i].id = static_cast<int>(i);
  Connection c;
  c.plane_a = 2, c.plane_b = 0;
  m.connections.push_back(c);
  c.plane_a = 4, c.plane_b = 5;
  m.connections.push_back(c);
  m.vertices = {GraphVertex{0, Vec3(1, 1, 1)}, GraphVertex{1, Vec3(2, 2, 2)}};
  return m;
}

TEST(BatchChecks, StoreysAreLevelsOfLargeFloorsCountedFromTheLowest) {
  const std::vector<BatchStorey> s = batchStoreys(threeStoreys());
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].planes, (std::vector<int>{2, 4}));
  EXPECT_DOUBLE_EQ(s[0].height_m, 0.0);  // its largest floor's
  EXPECT_EQ(s[1].planes, (std::vector<int>{0}));
  EXPECT_EQ(s[2].planes, (std::vector<int>{3, 5}));
  EXPECT_DOUBLE_EQ(s[2].height_m, 6.4);
  // Closer storeys stay apart when the gap is wider than same_storey_m.
  StoreyConfig tight;
  tight.same_storey_m = 0.2;
  EXPECT_EQ(batchStoreys(threeStoreys(), tight).size(), 5u);
}

TEST(BatchChecks, AStoreyReachesAnotherWhenSomeFloorOfOneJoinsSomeFloorOfTheOther) {
  const Map m = threeStoreys();
  const std::vector<BatchStorey> storeys = batchStoreys(m);
  auto run = [&](const std::string& text) {
    StoreyCheck c;
    const Status s = parseStoreyCheck(text, &c);
    EXPECT_TRUE(s.ok()) << s.message();
    return evaluateStoreyCheck(c, m, storeys);
  };
  CheckOutcome o = run("storey 0 reaches storey 1");
  EXPECT_TRUE(o.passed) << o.message;
  EXPECT_EQ(o.message, "storey 0 (at 0.00 m) reaches storey 1 (at 3.00 m): plane 2 to plane 0");
  o = run("storey 0 reaches storey 2");
  EXPECT_TRUE(o.passed) << o.message;
  EXPECT_EQ(o.message, "storey 0 (at 0.00 m) reaches storey 2 (at 6.40 m): plane 4 to plane 5");
  o = run("storey 1 reaches storey 2");
  EXPECT_FALSE(o.passed);
  EXPECT_EQ(o.message, "storey 1 (at 3.00 m) does not reach storey 2 (at 6.40 m): no floor of one joins a floor of the other");
  EXPECT_TRUE(run("  storey 1   does not reach storey 2 ").passed);
  EXPECT_FALSE(run("storey 0 does not reach storey 1").passed);
  o = run("storey 0 reaches storey 3");
  EXPECT_FALSE(o.passed);
  EXPECT_NE(o.message.find("the map has 3 storeys"), std::string::npos) << o.message;
  StoreyCheck c;
  for (const char* bad : {"storey 0 reach storey 1", "storey a reaches storey 1", "storey 0 reaches 1", "", "storey -1 reaches storey 0"}) {
    const Status s = parseStoreyCheck(bad, &c);
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.message().find("'storey A reaches storey B'"), std::string::npos) << s.message();
  }
}

BatchEntryResult result(const std::string& name, BatchMapOutcome map) {
  BatchEntryResult r;
  r.name = name;
  r.inputs = {name + ".pcd"};
  r.output = name + ".pmap";
  r.map = map;
  r.time_s = 1.2345;
  if (map == BatchMapOutcome::kFailed) r.error = name + ".pcd: PCD is truncated";
  if (map == BatchMapOutcome::kCompiled) r.reason = "no map at the output yet";
  r.planes = 4;
  r.storeys = {{0.0, {1}}, {3.0, {0, 2}}};
  return r;
}

TEST(BatchSummary, ExitCodesPutAMissingMapBeforeAFailedCheck) {
  BatchSummary s;
  s.entries = {result("a", BatchMapOutcome::kCompiled), result("b", BatchMapOutcome::kUpToDate)};
  EXPECT_EQ(batchExitCode(s), kBatchExitOk);
  s.entries[1].checks = {{"storey 0 reaches storey 1", false, "does not reach"}};
  EXPECT_EQ(batchExitCode(s), kBatchExitCheckFailed);
  s.entries.push_back(result("c", BatchMapOutcome::kFailed));
  EXPECT_EQ(batchExitCode(s), kBatchExitEntryFailed);
}

TEST(BatchSummary, JsonRoundTrips) {
  BatchSummary s;
  s.shard = {2, 3};
  s.entries_total = 7;
  s.wall_s = 3.5;
  s.entries = {result("a", BatchMapOutcome::kCompiled), result("b", BatchMapOutcome::kFailed)};
  s.entries[0].checks = {{"storey 0 reaches storey 1", true, "storey 0 ... reaches ..."}};
  BatchSummary back;
  const Status st = parseBatchSummaryJson(batchSummaryJson(s), "s.json", &back);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(back.shard.index, 2);
  EXPECT_EQ(back.shard.count, 3);
  EXPECT_EQ(back.entries_total, 7);
  ASSERT_EQ(back.entries.size(), 2u);
  EXPECT_EQ(back.entries[0].map, BatchMapOutcome::kCompiled);
  EXPECT_EQ(back.entries[0].reason, "no map at the output yet");
  EXPECT_DOUBLE_EQ(back.entries[0].time_s, 1.235);  // milliseconds kept
  EXPECT_EQ(back.entries[0].checks.at(0).check, "storey 0 reaches storey 1");
  ASSERT_EQ(back.entries[0].storeys.size(), 2u);
  EXPECT_EQ(back.entries[0].storeys[1].height_m, 3.0);
  EXPECT_EQ(back.entries[0].storeys[1].planes, (std::vector<int>{0, 2}));
  EXPECT_EQ(back.entries[1].error, "b.pcd: PCD is truncated");
  EXPECT_EQ(batchSummaryJson(back), batchSummaryJson(s));
  EXPECT_FALSE(parseBatchSummaryJson("{\"format\": \"x\"}", "s.json", &back).ok());
  // Keys of the wrong type are refusals, not exceptions.
  for (const char* bad : {"[1]", "{\"format\": 3}", "{\"format\": \"planemapc-batch-summary\", \"format_version\": \"1\"}",
                          "{\"format\": \"planemapc-batch-summary\", \"format_version\": 1, \"shard\": 2}",
                          "{\"format\": \"planemapc-batch-summary\", \"format_version\": 1, \"shard\": {\"index\": 1, \"count\": 1}, "
                          "\"entries_total\": 1, \"wall_s\": 1, \"entries\": [{\"name\": 1}]}"}) {
    const Status refused = parseBatchSummaryJson(bad, "s.json", &back);
    EXPECT_FALSE(refused.ok()) << bad;
    EXPECT_EQ(refused.message().rfind("s.json: ", 0), 0u) << refused.message();
  }
  EXPECT_NE(parseBatchSummaryJson("{", "s.json", &back).message().find("s.json: not JSON"), std::string::npos);
}

TEST(BatchSummary, XmlEscapeLeavesNothingAParserRefuses) {
  EXPECT_EQ(xmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(xmlEscape("x\ny\tz"), "x&#10;y&#9;z");
  EXPECT_EQ(xmlEscape("x\ny\tz<", false), "x\ny\tz&lt;");  // an element's text keeps its lines
  EXPECT_EQ(xmlEscape(std::string("\x01", 1)), "\xef\xbf\xbd");
  EXPECT_EQ(xmlEscape("caf\xc3\xa9"), "caf\xc3\xa9");             // valid UTF-8 stays
  EXPECT_EQ(xmlEscape("\xff" "a"), "\xef\xbf\xbd" "a");             // invalid byte
  EXPECT_EQ(xmlEscape("\xc3"), "\xef\xbf\xbd");                     // truncated sequence
  EXPECT_EQ(xmlEscape("\xed\xa0\x80"), "\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd");  // a surrogate
  EXPECT_EQ(xmlEscape("\xef\xbf\xbf"), "\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd");  // U+FFFF
}

TEST(BatchSummary, JunitHasATestCasePerEntryAndAFailureForEachFailedOne) {
  BatchSummary s;
  s.entries = {result("ok<1>", BatchMapOutcome::kUpToDate), result("broken", BatchMapOutcome::kFailed),
               result("cut", BatchMapOutcome::kCompiled)};
  s.entries[2].checks = {{"storey 0 reaches storey 1", false, "storey 0 (at 0.00 m) does not reach \"1\""}};
  const std::string x = batchJunitXml(s);
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = x.find(what); p != std::string::npos; p = x.find(what, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<testcase "), 3u);
  EXPECT_EQ(count("<failure "), 2u);
  EXPECT_NE(x.find("tests=\"3\" failures=\"2\""), std::string::npos) << x;
  EXPECT_NE(x.find("name=\"ok&lt;1&gt;\""), std::string::npos);
  EXPECT_NE(x.find("type=\"compile\" message=\"broken.pcd: PCD is truncated\""), std::string::npos) << x;
  EXPECT_NE(x.find("type=\"check\" message=\"check &apos;storey 0 reaches storey 1&apos; failed: storey 0 (at 0.00 m) "
                   "does not reach &quot;1&quot;\""),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("time=\"1.235\""), std::string::npos);
  EXPECT_EQ(x.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n", 0), 0u);
}

TEST(BatchSummary, MergeTakesEveryShardOnceAndNoEntryTwice) {
  BatchSummary a, b;
  a.shard = {1, 2};
  b.shard = {2, 2};
  a.entries_total = b.entries_total = 3;
  a.entries = {result("a", BatchMapOutcome::kCompiled), result("c", BatchMapOutcome::kUpToDate)};
  b.entries = {result("b", BatchMapOutcome::kFailed)};
  a.wall_s = 1.0;
  b.wall_s = 2.0;
  BatchSummary m;
  Status s = mergeBatchSummaries({b, a}, {"b.json", "a.json"}, &m);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(m.entries.size(), 3u);
  EXPECT_EQ(m.entries[1].name, "b");  // sorted again
  EXPECT_EQ(m.shard.count, 1);
  EXPECT_DOUBLE_EQ(m.wall_s, 3.0);
  EXPECT_EQ(batchExitCode(m), kBatchExitEntryFailed);
  s = mergeBatchSummaries({a}, {"a.json"}, &m);
  EXPECT_NE(s.message().find("shard 2/2 is missing"), std::string::npos) << s.message();
  s = mergeBatchSummaries({a, a}, {"a.json", "a2.json"}, &m);
  EXPECT_NE(s.message().find("a.json and a2.json are both shard 1/2"), std::string::npos) << s.message();
  BatchSummary c = b;
  c.shard = {2, 3};
  s = mergeBatchSummaries({a, c}, {"a.json", "c.json"}, &m);
  EXPECT_NE(s.message().find("different batches"), std::string::npos) << s.message();
  c = b;
  c.entries.push_back(result("a", BatchMapOutcome::kCompiled));
  c.entries_total = 3;
  s = mergeBatchSummaries({a, c}, {"a.json", "c.json"}, &m);
  EXPECT_NE(s.message().find("the entry 'a' is in two summaries"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace planemap::compiler
