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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    using namespace planemap::compiler;
    CompilerConfig config;
    const planemap::Status s = applyConfigYaml(text, "fuzz.yaml", &config);
    if (!s.ok()) {
      checkRefusal(s);
      return 0;
    }
    const planemap::Status v = validateConfig(config);
    if (!v.ok()) fail("an accepted compiler config does not validate", v.message());
    const std::string yaml = configToYaml(config);
    CompilerConfig again;
    const planemap::Status r = applyConfigYaml(yaml, "round trip", &again);
    if (!r.ok()) fail("the compiler config's own YAML is refused", r.message() + "\n" + yaml);
    if (configToYaml(again) != yaml) fail("the compiler config's YAML does not read back the same", yaml);
  } else {
    using namespace planemap::runtime;
    PlannerConfig config;
    const planemap::Status s = applyPlannerYaml(text, "fuzz.yaml", &config);
    if (!s.ok()) {
      checkRefusal(s);
      return 0;
    }
    const std::string yaml = plannerConfigToYaml(config);
    PlannerConfig again;
    const planemap::Status r = applyPlannerYaml(yaml, "round trip", &again);
    if (!r.ok()) fail("the planner config's own YAML is refused", r.message() + "\n" + yaml);
    if (plannerConfigToYaml(again) != yaml) fail("the planner config's YAML does not read back the same", yaml);
  }
  return 0;
}
