// Links planemap::runtime alone; tests/cli/check_runtime_links.sh checks its shared libraries.
#include <cstdio>

#include "planemap/common/map_io.hpp"
#include "planemap/runtime/graph_search.hpp"

int main(int argc, char** argv) {
  if (argc < 2) return 0;
  planemap::Map map;
  const planemap::Status s = planemap::readMap(argv[1], &map);
  std::printf("%s\n", s.toString().c_str());
  return s.ok() ? 0 : 1;
}
