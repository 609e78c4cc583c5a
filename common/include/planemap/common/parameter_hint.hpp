#pragma once
// For the programs' config errors: the parameter a message names and a value to try. The
// config adapters name the key ("config grid.resolution_m = -1 is outside [0.001, 1]",
// "--set: unknown config key 'grid.resolution'"); the programs append what to try from their
// parameter tables: the default of a known key, the nearest known key of an unknown one.
#include <algorithm>
#include <cctype>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace planemap {

struct ParameterDefault {
  std::string key;            ///< dotted, e.g. "grid.resolution_m"
  std::string default_value;  ///< as the config takes it
};

/// "--set key=value", the CLIs' way to give one setting.
inline std::string setFlag(const std::string& key, const std::string& value) { return "--set " + key + "=" + value; }

namespace detail {
inline std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}
}  // namespace detail

/// What to append to a config error `message`, "" when it names no parameter: for
/// "unknown ... key 'K'" the nearest known key ("; did you mean 'grid.resolution_m'? ..."),
/// for a message that names a known key its default ("; try grid.resolution_m=0.1, the default").
/// `setting(key, value)` spells one setting the way the caller takes it ("--set key=value" for
/// the CLIs); `list_hint` says what lists every key (for an unknown key with no near match).
inline std::string parameterHint(const std::string& message, const std::vector<ParameterDefault>& params,
                                 const std::function<std::string(const std::string&, const std::string&)>& setting,
                                 const std::string& list_hint) {
  const auto unknown = message.find("unknown config key '") != std::string::npos ? message.find("unknown config key '") + 20
                       : message.find("unknown key '") != std::string::npos    ? message.find("unknown key '") + 13
                                                                               : std::string::npos;
  if (unknown != std::string::npos) {
    const std::string key = message.substr(unknown, message.find('\'', unknown) - unknown);
    const ParameterDefault* best = nullptr;
    std::size_t best_d = 0;
    for (const ParameterDefault& p : params) {
      const std::size_t d = detail::editDistance(key, p.key);
      if (!best || d < best_d) best = &p, best_d = d;
    }
    if (!best || best_d > std::max<std::size_t>(3, key.size() / 3)) return "; " + list_hint;
    return "; did you mean '" + best->key + "'? e.g. " + setting(best->key, best->default_value);
  }
  // The longest known key the message names (so that "a.b_m" wins over "a.b").
  const ParameterDefault* named = nullptr;
  for (const ParameterDefault& p : params) {
    const auto at = message.find(p.key);
    if (at == std::string::npos) continue;
    const auto end = at + p.key.size();
    if (at > 0 && (std::isalnum(static_cast<unsigned char>(message[at - 1])) || message[at - 1] == '_' || message[at - 1] == '.')) continue;
    if (end < message.size() && (std::isalnum(static_cast<unsigned char>(message[end])) || message[end] == '_')) continue;
    if (!named || p.key.size() > named->key.size()) named = &p;
  }
  if (!named || message.find(named->key + "=") != std::string::npos) return "";
  return "; try " + setting(named->key, named->default_value) + " (the default)";
}

}  // namespace planemap
