#include "route_scenes.hpp"

#include <sstream>

namespace planemap::testing {

std::string corridorScene(double L) {
  std::ostringstream s;
  s << "name: corridor\n"
    << "description: \"A straight corridor " << L << " m long, 3 m wide, with a 1 m pillar in the middle.\"\n"
    << "density_per_m2: 400\nnoise_m: 0.01\nslabs:\n"
    << "  - {name: floor, polygon: [[0, 0], [" << L << ", 0], [" << L << ", 3], [0, 3]], z_m: 0.0, thickness_m: 0.2}\n"
    << "walls:\n"
    << "  - {name: south, from: [0, 0], to: [" << L << ", 0], z_m: 0.0, height_m: 1.0, thickness_m: 0.2}\n"
    << "  - {name: north, from: [0, 3], to: [" << L << ", 3], z_m: 0.0, height_m: 1.0, thickness_m: 0.2}\n"
    << "boxes:\n"
    << "  - {name: pillar, min: [" << L / 2 - 0.5 << ", 1.0, -0.05], max: [" << L / 2 + 0.5 << ", 2.0, 1.5]}\n"
    << "queries:\n"
    << "  - {name: along, start: [1, 1.5, 0, 0], goal: [" << L - 1 << ", 1.5, 0, 0]}\n";
  return s.str();
}

std::string garageScene(int K, double Lx) {
  const double H = 3.0, run = 12.0, W = 8.0, lane = 2.6;
  std::ostringstream s;
  s << "name: garage\n"
    << "description: \"A " << K << "-storey garage, floors " << Lx << " x " << W << " m, ramps in side lanes.\"\n"
    << "density_per_m2: 400\nnoise_m: 0.01\nslabs:\n";
  auto pad = [&](const char* name, int i, double x0, double x1, double y0, double y1) {
    s << "  - {name: " << name << i << ", polygon: [[" << x0 << ", " << y0 << "], [" << x1 << ", " << y0 << "], [" << x1
      << ", " << y1 << "], [" << x0 << ", " << y1 << "]], z_m: " << H * i << ", thickness_m: 0.2}\n";
  };
  for (int i = 0; i <= K; ++i) {
    pad("floor", i, 0, Lx, 0, W);
    // Even ramps climb +x in lane A (beside y = W), odd ones −x in lane B (beside y = 0); a
    // floor carries a pad where its ramp up leaves and where the ramp from below arrives.
    if (i < K) {
      if (i % 2 == 0) pad("bottom_pad", i, 0, 2, W, W + lane);
      else pad("bottom_pad", i, Lx - 2, Lx, -lane, 0);
    }
    if (i > 0) {
      if ((i - 1) % 2 == 0) pad("top_pad", i, 2 + run, 2 + run + 3, W, W + lane);
      else pad("top_pad", i, Lx - 2 - run - 3, Lx - 2 - run, -lane, 0);
    }
  }
  s << "ramps:\n";
  for (int j = 0; j < K; ++j) {
    if (j % 2 == 0)
      s << "  - {name: ramp" << j << ", start: [2, " << W + lane / 2 << ", " << H * j << "], yaw_deg: 0, run_m: " << run
        << ", rise_m: " << H << ", width_m: " << lane << "}\n";
    else
      s << "  - {name: ramp" << j << ", start: [" << Lx - 2 << ", " << -lane / 2 << ", " << H * j
        << "], yaw_deg: 180, run_m: " << run << ", rise_m: " << H << ", width_m: " << lane << "}\n";
  }
  s << "queries:\n"
    << "  - {name: up, start: [" << Lx - 3 << ", 4, 0, 180], goal: [" << (K % 2 == 0 ? Lx - 3 : 3.0) << ", 4, " << H * K
    << ", 0]}\n";
  return s.str();
}

}  // namespace planemap::testing
