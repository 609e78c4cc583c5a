// The batch summary in JSON (nlohmann_json) and JUnit XML, and the merge of shards.
#include "batch_summary.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "planemap/common/one_line.hpp"

namespace planemap::compiler {
namespace {

constexpr const char* kFormat = "planemapc-batch-summary";
constexpr int kFormatVersion = 1;
/// Shard counts, indices and entry totals a summary may state (merge sizes a table by the count).
constexpr long long kMaxSummaryCount = 1000000;

/// Seconds with millisecond resolution, as JUnit's time attributes carry them.
double roundMs(double s) { return std::round(s * 1000.0) / 1000.0; }

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", s);
  return buf;
}

/// The length of the valid UTF-8 sequence at text[i] that XML 1.0 allows, or 0.
std::size_t utf8Length(const std::string& text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xbf;  // the second byte's range (overlongs, surrogates, > U+10FFFF excluded)
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2;
  } else if (c >= 0xe0 && c <= 0xef) {
    n = 3;
    if (c == 0xe0) lo = 0xa0;
    if (c == 0xed) hi = 0x9f;
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4;
    if (c == 0xf0) lo = 0x90;
    if (c == 0xf4) hi = 0x8f;
  } else {
    return 0;
  }
  if (i + n > text.size() || byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xbf) return 0;
  }
  // U+FFFE and U+FFFF are not XML characters.
  if (n == 3 && c == 0xef && byte(i + 1) == 0xbf && byte(i + 2) >= 0xbe) return 0;
  return n;
}

nlohmann::json entryJson(const BatchEntryResult& e) {
  nlohmann::json j = {{"name", e.name}, {"inputs", e.inputs}, {"output", e.output}, {"map", toString(e.map)},
                      {"passed", e.passed()}, {"time_s", roundMs(e.time_s)}};
  if (!e.reason.empty()) j["reason"] = e.reason;
  if (!e.error.empty()) j["error"] = e.error;
  if (e.map != BatchMapOutcome::kFailed) {
    j["planes"] = e.planes;
    j["connections"] = e.connections;
    nlohmann::json storeys = nlohmann::json::array();
    for (const BatchStorey& s : e.storeys) storeys.push_back({{"height_m", std::round(s.height_m * 1000.0) / 1000.0}, {"planes", s.planes}});
    j["storeys"] = storeys;
  }
  j["checks"] = nlohmann::json::array();
  for (const BatchCheckResult& c : e.checks) j["checks"].push_back({{"check", c.check}, {"passed", c.passed}, {"message", c.message}});
  return j;
}

Status entryFromJson(const nlohmann::json& j, BatchEntryResult* e) {
  e->name = j.at("name").get<std::string>();
  e->inputs = j.at("inputs").get<std::vector<std::string>>();
  e->output = j.at("output").get<std::string>();
  const std::string map = j.at("map").get<std::string>();
  if (map == "compiled") {
    e->map = BatchMapOutcome::kCompiled;
  } else if (map == "up_to_date") {
    e->map = BatchMapOutcome::kUpToDate;
  } else if (map == "failed") {
    e->map = BatchMapOutcome::kFailed;
  } else {
    return Status(StatusCode::kBadFormat, "entry '" + e->name + "' has map '" + oneLine(map) + "' (compiled, up_to_date or failed)");
  }
  e->reason = j.value("reason", "");
  e->error = j.value("error", "");
  e->time_s = j.at("time_s").get<double>();
  e->planes = j.value("planes", 0);
  e->connections = j.value("connections", 0);
  for (const nlohmann::json& s : j.value("storeys", nlohmann::json::array())) {
    e->storeys.push_back({s.at("height_m").get<double>(), s.at("planes").get<std::vector<int>>()});
  }
  for (const nlohmann::json& c : j.at("checks")) {
    e->checks.push_back({c.at("check").get<std::string>(), c.at("passed").get<bool>(), c.at("message").get<std::string>()});
  }
  return Status::Ok();
}

/// The <failure> of an entry, or "" when it passed.
std::string junitFailure(const BatchEntryResult& e) {
  if (e.map == BatchMapOutcome::kFailed) {
    std::string inputs;
    for (const std::string& i : e.inputs) inputs += (inputs.empty() ? "" : ", ") + i;
    return "      <failure type=\"compile\" message=\"" + xmlEscape(e.error) + "\">" +
           xmlEscape("inputs: " + inputs + "\noutput: " + e.output + "\n" + e.error + "\n", false) + "</failure>\n";
  }
  std::string first, all;
  int failed = 0;
  for (const BatchCheckResult& c : e.checks) {
    if (c.passed) continue;
    ++failed;
    if (first.empty()) first = "check '" + c.check + "' failed: " + c.message;
    all += "check '" + c.check + "' failed: " + c.message + "\n";
  }
  if (failed == 0) return "";
  const std::string message = failed == 1 ? first : first + " (and " + std::to_string(failed - 1) + " more)";
  return "      <failure type=\"check\" message=\"" + xmlEscape(message) + "\">" + xmlEscape(all, false) + "</failure>\n";
}

std::string junitOut(const BatchEntryResult& e) {
  if (e.map == BatchMapOutcome::kFailed) return "";
  std::string s = std::string(e.map == BatchMapOutcome::kCompiled ? "compiled (" + e.reason + ")" : "up to date") + ": " +
                  e.output + ", " + std::to_string(e.planes) + " planes, " + std::to_string(e.connections) + " connections, " +
                  std::to_string(e.storeys.size()) + " storeys\n";
  for (const BatchCheckResult& c : e.checks) s += "check '" + c.check + "' " + (c.passed ? "passed" : "failed") + ": " + c.message + "\n";
  return "      <system-out>" + xmlEscape(s, false) + "</system-out>\n";
}

}  // namespace

const char* toString(BatchMapOutcome outcome) {
  switch (outcome) {
    case BatchMapOutcome::kCompiled: return "compiled";
    case BatchMapOutcome::kUpToDate: return "up_to_date";
    case BatchMapOutcome::kFailed: return "failed";
  }
  return "failed";
}

bool BatchEntryResult::passed() const {
  return map != BatchMapOutcome::kFailed &&
         std::all_of(checks.begin(), checks.end(), [](const BatchCheckResult& c) { return c.passed; });
}

int batchExitCode(const BatchSummary& summary) {
  const auto& es = summary.entries;
  if (std::any_of(es.begin(), es.end(), [](const BatchEntryResult& e) { return e.map == BatchMapOutcome::kFailed; })) {
    return kBatchExitEntryFailed;
  }
  if (std::any_of(es.begin(), es.end(), [](const BatchEntryResult& e) { return !e.passed(); })) return kBatchExitCheckFailed;
  return kBatchExitOk;
}

std::string batchSummaryJson(const BatchSummary& summary) {
  int compiled = 0, up_to_date = 0, failed = 0, checks_failed = 0, passed = 0;
  for (const BatchEntryResult& e : summary.entries) {
    compiled += e.map == BatchMapOutcome::kCompiled;
    up_to_date += e.map == BatchMapOutcome::kUpToDate;
    failed += e.map == BatchMapOutcome::kFailed;
    checks_failed += e.map != BatchMapOutcome::kFailed && !e.passed();
    passed += e.passed();
  }
  nlohmann::json j;
  j["format"] = kFormat;
  j["format_version"] = kFormatVersion;
  j["shard"] = {{"index", summary.shard.index}, {"count", summary.shard.count}};
  j["entries_total"] = summary.entries_total;
  j["wall_s"] = roundMs(summary.wall_s);
  j["counts"] = {{"entries", summary.entries.size()}, {"compiled", compiled}, {"up_to_date", up_to_date},
                 {"failed", failed}, {"checks_failed", checks_failed}, {"passed", passed}};
  j["exit_code"] = batchExitCode(summary);
  j["entries"] = nlohmann::json::array();
  for (const BatchEntryResult& e : summary.entries) j["entries"].push_back(entryJson(e));
  // Paths and messages are bytes: invalid UTF-8 becomes U+FFFD rather than an exception.
  return j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

Status parseBatchSummaryJson(const std::string& text, const std::string& source, BatchSummary* summary) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status(StatusCode::kBadFormat, source + ": not JSON");
  // value() throws on a key of another type: the tag and version are looked at by hand.
  const auto format = j.is_object() ? j.find("format") : j.end();
  if (!j.is_object() || format == j.end() || *format != kFormat) {
    return Status(StatusCode::kBadFormat, source + ": not a planemapc batch summary (no \"format\": \"" + kFormat + "\")");
  }
  const auto version = j.find("format_version");
  if (version == j.end() || *version != kFormatVersion) {
    return Status(StatusCode::kUnsupportedVersion,
                  source + ": summary format version " + (version == j.end() ? std::string("missing") : oneLine(version->dump())) +
                      ", this build reads " + std::to_string(kFormatVersion));
  }
  BatchSummary s;
  try {
    // Whole numbers of a sane size only: a float out of int's range would be undefined, and a
    // shard count sizes merge's table.
    auto integer = [&](const nlohmann::json& v, const char* name, int* out) {
      if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > kMaxSummaryCount) {
        return Status(StatusCode::kBadFormat, source + ": " + name + " is " + oneLine(v.dump()) + ", not a whole number from 0 to " +
                                                  std::to_string(kMaxSummaryCount));
      }
      *out = static_cast<int>(v.get<long long>());
      return Status::Ok();
    };
    for (const Status& st : {integer(j.at("shard").at("index"), "shard.index", &s.shard.index),
                             integer(j.at("shard").at("count"), "shard.count", &s.shard.count),
                             integer(j.at("entries_total"), "entries_total", &s.entries_total)}) {
      if (!st.ok()) return st;
    }
    s.wall_s = j.at("wall_s").get<double>();
    for (const nlohmann::json& e : j.at("entries")) {
      BatchEntryResult r;
      const Status st = entryFromJson(e, &r);
      if (!st.ok()) return Status(st.code(), source + ": " + st.message());
      s.entries.push_back(std::move(r));
    }
  } catch (const nlohmann::json::exception& e) {
    return Status(StatusCode::kBadFormat, source + ": " + oneLine(e.what()));
  }
  if (s.shard.count < 1 || s.shard.index < 1 || s.shard.index > s.shard.count) {
    return Status(StatusCode::kBadFormat, source + ": shard " + std::to_string(s.shard.index) + "/" + std::to_string(s.shard.count) + " is not I/N");
  }
  *summary = std::move(s);
  return Status::Ok();
}

std::string xmlEscape(const std::string& text, bool attribute) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {
      const std::size_t n = utf8Length(text, i);
      if (n == 0) {
        out += "\xef\xbf\xbd";  // U+FFFD
        ++i;
      } else {
        out.append(text, i, n);
        i += n;
      }
      continue;
    }
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      case '\t': out += attribute ? "&#9;" : "\t"; break;
      case '\n': out += attribute ? "&#10;" : "\n"; break;
      case '\r': out += "&#13;"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          out += "\xef\xbf\xbd";
        } else {
          out += static_cast<char>(c);
        }
    }
    ++i;
  }
  return out;
}

std::string batchJunitXml(const BatchSummary& summary) {
  int failures = 0;
  double time_s = 0.0;
  for (const BatchEntryResult& e : summary.entries) {
    failures += !e.passed();
    time_s += roundMs(e.time_s);
  }
  const std::string counts = " tests=\"" + std::to_string(summary.entries.size()) + "\" failures=\"" + std::to_string(failures) +
                             "\" errors=\"0\" time=\"" + seconds(time_s) + "\"";
  std::string suite_name = "planemapc batch";
  if (summary.shard.count > 1) suite_name += " shard " + std::to_string(summary.shard.index) + "/" + std::to_string(summary.shard.count);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites name=\"" << xmlEscape(suite_name) << "\"" << counts << ">\n";
  x << "  <testsuite name=\"" << xmlEscape(suite_name) << "\"" << counts << " skipped=\"0\">\n";
  for (const BatchEntryResult& e : summary.entries) {
    x << "    <testcase classname=\"planemapc.batch\" name=\"" << xmlEscape(e.name) << "\" time=\"" << seconds(roundMs(e.time_s))
      << "\">\n";
    x << junitFailure(e) << junitOut(e);
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

Status mergeBatchSummaries(const std::vector<BatchSummary>& shards, const std::vector<std::string>& sources, BatchSummary* merged) {
  if (shards.empty()) return Status(StatusCode::kInvalidArgument, "merge: no summaries given");
  const int count = shards.front().shard.count;
  const int total = shards.front().entries_total;
  std::vector<std::string> seen(static_cast<std::size_t>(count) + 1);
  BatchSummary m;
  std::set<std::string> names;
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const BatchSummary& s = shards[k];
    const std::string& src = sources.at(k);
    if (s.shard.count != count || s.entries_total != total) {
      return Status(StatusCode::kInvalidArgument,
                    "merge: " + src + " is shard " + std::to_string(s.shard.index) + "/" + std::to_string(s.shard.count) + " of " +
                        std::to_string(s.entries_total) + " entries, " + sources.front() + " one of " + std::to_string(count) +
                        " shards of " + std::to_string(total) + " (summaries of different batches?)");
    }
    std::string& first = seen[static_cast<std::size_t>(s.shard.index)];
    if (!first.empty()) {
      return Status(StatusCode::kInvalidArgument, "merge: " + first + " and " + src + " are both shard " +
                                                      std::to_string(s.shard.index) + "/" + std::to_string(count));
    }
    first = src;
    for (const BatchEntryResult& e : s.entries) {
      if (!names.insert(e.name).second) {
        return Status(StatusCode::kInvalidArgument, "merge: the entry '" + e.name + "' is in two summaries (" + src + " and another)");
      }
      m.entries.push_back(e);
    }
    m.wall_s += s.wall_s;
  }
  for (int i = 1; i <= count; ++i) {
    if (seen[static_cast<std::size_t>(i)].empty()) {
      return Status(StatusCode::kInvalidArgument, "merge: shard " + std::to_string(i) + "/" + std::to_string(count) +
                                                      " is missing (pass the summary of every shard)");
    }
  }
  if (static_cast<int>(m.entries.size()) != total) {
    return Status(StatusCode::kInvalidArgument, "merge: the shards hold " + std::to_string(m.entries.size()) + " entries, their batch " +
                                                    std::to_string(total));
  }
  std::sort(m.entries.begin(), m.entries.end(), [](const BatchEntryResult& a, const BatchEntryResult& b) { return a.name < b.name; });
  m.shard = BatchShard{};
  m.entries_total = total;
  *merged = std::move(m);
  return Status::Ok();
}

}  // namespace planemap::compiler
