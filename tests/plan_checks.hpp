#pragma once
// What every planner test asks of a plan (status ok, every constraint at 50 Hz within 1 %, the
// start and goal poses, plane switches on their connection lines, continuity), shared by the
// planner and route tests.
#include <string>

#include "planemap/runtime/planner.hpp"
#include "scene.hpp"

namespace planemap::testing {

using runtime::PlanResult;
using runtime::PlannerConfig;
using runtime::Query;

Query queryOf(const scenes::QuerySpec& q);
/// Reports every failure with `what` in its message (gtest assertions).
void checkPlan(const Map& map, const Query& q, const PlanResult& r, const PlannerConfig& config, const std::string& what);

}  // namespace planemap::testing
