// libFuzzer target: the YAML config adapters of planemapc (CompilerConfig, compiler/src/
// config_yaml.cpp) and planemap-plan (PlannerConfig, runtime/tools/planner_config_yaml.cpp)
// on arbitrary text. The first byte picks the adapter (even: compiler, odd: planner), the rest
// is the file. Every input must come back as a Status (no exception, crash or sanitizer
// report); a refusal is one line; an accepted config validates, and its YAML (what every map
// stores) reads back to the same config.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "planemap/compiler/config_yaml.hpp"
#include "planner_config_yaml.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_config_yaml: %s: %s\n", what, detail.c_str());
  std::abort();
}

void checkRefusal(const planemap::Status& s) {
  if (s.message().empty()) fail("a refusal without a message", "");
  if (s.message().find('\n') != std::string::npos) fail("a refusal of more than one line", s.message());
}

/// One adapter on the text: refused with one line, or accepted, valid (`validate`) and read
/// back from its own YAML to the same YAML.
template <class Config, class Apply, class ToYaml, class Validate>
void checkAdapter(const std::string& text, const char* name, Apply apply, ToYaml to_yaml, Validate validate) {
  Config config;
  const planemap::Status s = apply(text, "fuzz.yaml", &config);
  if (!s.ok()) return checkRefusal(s);
  const planemap::Status v = validate(config);
  if (!v.ok()) fail((std::string("an accepted ") + name + " config does not validate").c_str(), v.message());
  const std::string yaml = to_yaml(config);
  Config again;
  const planemap::Status r = apply(yaml, "round trip", &again);
  if (!r.ok()) fail((std::string("the ") + name + " config's own YAML is refused").c_str(), r.message() + "\n" + yaml);
  if (to_yaml(again) != yaml) fail((std::string("the ") + name + " config's YAML does not read back the same").c_str(), yaml);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    using planemap::compiler::CompilerConfig;
    checkAdapter<CompilerConfig>(
        text, "compiler",
        [](const std::string& t, const std::string& where, CompilerConfig* c) { return planemap::compiler::applyConfigYaml(t, where, c); },
        [](const CompilerConfig& c) { return planemap::compiler::configToYaml(c); },
        [](const CompilerConfig& c) { return planemap::compiler::validateConfig(c); });
  } else {
    using planemap::runtime::PlannerConfig;
    checkAdapter<PlannerConfig>(
        text, "planner",
        [](const std::string& t, const std::string& where, PlannerConfig* c) { return planemap::runtime::applyPlannerYaml(t, where, c); },
        [](const PlannerConfig& c) { return planemap::runtime::plannerConfigToYaml(c); },
        [](const PlannerConfig&) { return planemap::Status::Ok(); });  // the adapter validates as it reads
  }
  return 0;
}
