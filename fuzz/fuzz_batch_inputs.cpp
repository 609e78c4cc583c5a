// libFuzzer target: what planemapc batch reads from files it did not write, on arbitrary text.
// The first byte picks the reader (even: a manifest, compiler/src/batch_manifest.cpp; odd: a
// shard's JSON summary, batch_summary.cpp, as `batch merge` reads it), the rest is the file.
// Every input must come back as a Status (no exception, crash or sanitizer report); a refusal
// is one line; an accepted summary writes back to JSON that reads to the same JSON, and its
// JUnit XML holds no control character that XML 1.0 forbids.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "batch_manifest.hpp"
#include "batch_summary.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_batch_inputs: %s: %s\n", what, detail.c_str());
  std::abort();
}

void checkRefusal(const planemap::Status& s) {
  if (s.message().empty()) fail("a refusal without a message", "");
  if (s.message().find('\n') != std::string::npos) fail("a refusal of more than one line", s.message());
}

void checkManifest(const std::string& text) {
  planemap::compiler::BatchSourceOptions options;
  options.output_dir = "maps";
  std::vector<planemap::compiler::BatchEntry> entries;
  const planemap::Status s = planemap::compiler::parseBatchManifest(text, "fuzz.yaml", "ci", options, &entries);
  if (!s.ok()) return checkRefusal(s);
  for (const auto& e : entries) {
    if (e.name.empty() || e.inputs.empty() || e.output.empty()) fail("an accepted entry without a name, input or output", e.name);
  }
  const planemap::Status f = planemap::compiler::finishBatchEntries(&entries);
  if (!f.ok()) checkRefusal(f);
}

void checkSummary(const std::string& text) {
  planemap::compiler::BatchSummary summary;
  const planemap::Status s = planemap::compiler::parseBatchSummaryJson(text, "fuzz.json", &summary);
  if (!s.ok()) return checkRefusal(s);
  const std::string json = planemap::compiler::batchSummaryJson(summary);
  planemap::compiler::BatchSummary again;
  const planemap::Status r = planemap::compiler::parseBatchSummaryJson(json, "round trip", &again);
  if (!r.ok()) fail("a summary's own JSON is refused", r.message() + "\n" + json);
  if (planemap::compiler::batchSummaryJson(again) != json) fail("a summary's JSON does not read back the same", json);
  const std::string xml = planemap::compiler::batchJunitXml(summary);
  for (const char c : xml) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) fail("a control character in the JUnit XML", xml);  // XML 1.0 allows tab and line feed
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    checkManifest(text);
  } else {
    checkSummary(text);
  }
  return 0;
}
