#include "batch_checks.hpp"

#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>

#include "planemap/common/map_diff.hpp"
#include "planemap/common/map_explain.hpp"
#include "planemap/common/one_line.hpp"

namespace planemap::compiler {
namespace {

/// The words of `text`, split at blanks.
std::vector<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

bool storeyNumber(const std::string& s, int* v) {
  if (s.empty() || s.size() > 4 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  *v = std::stoi(s);
  return true;
}

std::string storeyText(int k, const BatchStorey& s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "storey %d (at %.2f m)", k, s.height_m);
  return buf;
}

}  // namespace

std::vector<BatchStorey> batchStoreys(const Map& map, const StoreyConfig& config) {
  std::vector<BatchStorey> out;
  double below = 0.0, largest = 0.0;
  for (const Storey& f : mapStoreys(map, config.min_floor_area_m2)) {  // lowest first
    if (out.empty() || f.height_m - below > config.same_storey_m) {
      out.push_back(BatchStorey{f.height_m, {}});
      largest = 0.0;
    }
    out.back().planes.push_back(f.plane);
    if (f.safe_area_m2 > largest) largest = f.safe_area_m2, out.back().height_m = f.height_m;
    below = f.height_m;
  }
  return out;
}

Status parseStoreyCheck(const std::string& text, StoreyCheck* check) {
  const std::vector<std::string> w = words(text);
  StoreyCheck c;
  bool ok = false;
  if (w.size() == 5 && w[0] == "storey" && w[2] == "reaches" && w[3] == "storey") {
    ok = storeyNumber(w[1], &c.from) && storeyNumber(w[4], &c.to);
  } else if (w.size() == 7 && w[0] == "storey" && w[2] == "does" && w[3] == "not" && w[4] == "reach" && w[5] == "storey") {
    c.reaches = false;
    ok = storeyNumber(w[1], &c.from) && storeyNumber(w[6], &c.to);
  }
  if (!ok) {
    return Status(StatusCode::kInvalidArgument, "check '" + oneLine(text) +
                                                    "' is not 'storey A reaches storey B' or 'storey A does not reach storey B' "
                                                    "(A, B counted from 0, the lowest)");
  }
  *check = c;
  return Status::Ok();
}

CheckOutcome evaluateStoreyCheck(const StoreyCheck& check, const Map& map, const std::vector<BatchStorey>& storeys) {
  CheckOutcome out;
  const int n = static_cast<int>(storeys.size());
  if (check.from >= n || check.to >= n) {
    out.message = "the map has " + std::to_string(n) + " storeys (levels of floors of 20 m^2 Safe or more), so no storey " +
                  std::to_string(std::max(check.from, check.to));
    return out;
  }
  const BatchStorey& a = storeys[static_cast<std::size_t>(check.from)];
  const BatchStorey& b = storeys[static_cast<std::size_t>(check.to)];
  int via_a = -1, via_b = -1;
  for (const int pa : a.planes) {
    const std::set<int> reach = reachablePlanes(map, pa);
    const auto hit = std::find_if(b.planes.begin(), b.planes.end(), [&](int pb) { return reach.count(pb) > 0; });
    if (hit != b.planes.end()) {
      via_a = pa, via_b = *hit;
      break;
    }
  }
  const bool joined = via_a >= 0;
  out.passed = joined == check.reaches;
  out.message = storeyText(check.from, a) + (joined ? " reaches " : " does not reach ") + storeyText(check.to, b) +
                (joined ? ": plane " + std::to_string(via_a) + " to plane " + std::to_string(via_b)
                        : ": no floor of one joins a floor of the other");
  return out;
}

}  // namespace planemap::compiler
