#pragma once
// A hand-made two-plane map (a level floor and a 15° stair, linear ESDFs) and an MS problem
// over it, shared by the NLP's and the KKT solver's tests.
#include <random>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/runtime/ms_problem.hpp"

namespace planemap::testing {

using runtime::MsProblem;
using runtime::MsProblemSpec;
using runtime::OptimizerConfig;
using runtime::RobotLimits;

/// A 10 m × 10 m grid around the origin whose ESDF is a + bx x + by y.
PlaneGrid linearGrid(double a, double bx, double by);

/// A level floor around the origin and a 15° stair rising along +x from the line x = 2.
Map twoPlaneMap();

struct MsFixture {
  Map map = twoPlaneMap();
  RobotLimits limits;
  OptimizerConfig config;
  MsProblemSpec spec;
  MsFixture();
};

/// A point with positive durations and increasing arc lengths, otherwise random.
std::vector<double> randomPoint(const MsProblem& p, std::mt19937* rng);

}  // namespace planemap::testing
