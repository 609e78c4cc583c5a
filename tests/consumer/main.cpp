// Writes a one-plane map with the installed library and reads it back.
#include <cstdio>

#include "planemap/common/geometry.hpp"
#include "planemap/common/map_io.hpp"
#ifdef HAVE_RUNTIME
#include "planemap/runtime/planner.hpp"
#endif
#include "planemap/version.hpp"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  planemap::Map map;
  planemap::Plane p;
  p.world_from_plane = planemap::makePlaneFrame(planemap::Vec3::UnitZ(), planemap::Vec3::UnitX(), planemap::Vec3::Zero());
  p.polygon = {planemap::Vec2(0, 0), planemap::Vec2(1, 0), planemap::Vec2(1, 1)};
  p.grid.rows = 2;
  p.grid.cols = 3;
  p.grid.states.assign(6, 1);
  p.grid.esdf_m.assign(6, 0.2f);  // within the 2 x 3 grid's diagonal (validateMap checks it)
  map.planes.push_back(p);
  planemap::Status s = planemap::writeMap(map, argv[1]);
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.toString().c_str());
    return 1;
  }
  planemap::Map back;
  s = planemap::readMap(argv[1], &back);
  if (!s.ok() || back.planes.size() != 1 || back.planes[0].grid.cols != 3) {
    std::fprintf(stderr, "read back failed: %s\n", s.toString().c_str());
    return 1;
  }
#ifdef HAVE_RUNTIME
  // The installed runtime links and answers: a start far off the map has no plane under it.
  const planemap::runtime::Planner planner(back);
  planemap::runtime::Query q;
  q.start.position = planemap::Vec3(50, 50, 0);
  const planemap::runtime::PlanResult r = planner.plan(q);
  if (r.status != planemap::runtime::PlanStatus::kStartOutsideMap) {
    std::fprintf(stderr, "planner answered %s\n", planemap::runtime::toString(r.status));
    return 1;
  }
#endif
  std::printf("consumer of planemap %s: ok\n", PLANEMAP_VERSION_STRING);
  return 0;
}
