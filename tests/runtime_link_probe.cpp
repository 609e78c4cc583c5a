// Links planemap::runtime alone and uses the planner; tests/cli/check_runtime_links.sh checks
// the shared libraries it pulls in.
#include <cstdio>

#include "planemap/common/map_io.hpp"
#include "planemap/runtime/planner.hpp"

int main(int argc, char** argv) {
  if (argc < 2) return 0;
  planemap::Map map;
  const planemap::Status s = planemap::readMap(argv[1], &map);
  std::printf("%s\n", s.toString().c_str());
  if (!s.ok()) return 1;
  const planemap::runtime::Planner planner(map);
  const planemap::runtime::PlanResult r = planner.plan(planemap::runtime::Query{});
  std::printf("%s\n", planemap::runtime::toString(r.status));
  return 0;
}
