// The stair shape test (compiler/src/stair_sawtooth.*) against staircases, ramps and scatter
// drawn here with known geometry: the oracle is the drawn profile.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stair_sawtooth.hpp"

namespace planemap::compiler::detail {
namespace {

/// Offsets of points drawn on a staircase's treads and risers (rise, run; `steps` steps), seen
/// in the plane through the risers' middles, with Gaussian noise of `noise_m` on both.
std::vector<PlaneOffset> staircase(double rise, double run, int steps, int points, double noise_m, double riser_share,
                                   std::mt19937* rng) {
  const double theta = std::atan2(rise, run), c = std::cos(theta), s = std::sin(theta);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_m);
  std::vector<PlaneOffset> out;
  for (int k = 0; k < points; ++k) {
    const int step = static_cast<int>(u(*rng) * steps);
    double x, z;
    if (u(*rng) < riser_share) {  // on the riser at the step's start
      x = step * run;
      z = (step - 1 + u(*rng)) * rise;
    } else {
      x = step * run + u(*rng) * run;
      z = step * rise;
    }
    x += noise(*rng), z += noise(*rng);
    // The plane z = tan(theta) (x - run / 2) - rise / 2 + rise / 2 runs through the risers'
    // middles (x = k run, z = (k - 1/2) rise); in its frame: along = (x, z) . (c, s).
    const double zp = z + 0.5 * rise;  // shift so the plane passes through the origin
    const double xp = x;
    out.push_back({xp * c + zp * s, -xp * s + zp * c});
  }
  return out;
}

TEST(StairSawtooth, AStaircaseFitsFarBetterThanItsPlaneAndGivesItsSteps) {
  std::mt19937 rng(3);
  for (double noise : {0.0, 0.01, 0.02}) {
    for (auto [rise, run] : {std::pair{0.17, 0.28}, std::pair{0.2, 0.22}, std::pair{0.12, 0.33}}) {
      const auto pts = staircase(rise, run, 14, 60, noise, 0.3, &rng);
      const SawtoothFit fit = fitSawtooth(pts, std::atan2(rise, run), 0.05, 0.25, 0.15, 0.6, 0.075);
      // The sawtooth is run * sin(incl) high (0.11 m for the shallowest here): 2 cm of noise
      // on both axes leaves it less of a margin.
      EXPECT_LT(fit.ratio(), noise == 0.0 ? 0.15 : noise < 0.015 ? 0.4 : 0.7) << "noise " << noise << " rise " << rise << " run " << run;
      EXPECT_NEAR(fit.run_m, run, 0.03) << "noise " << noise << " rise " << rise;
      EXPECT_NEAR(fit.rise_m, rise, 0.03) << "noise " << noise << " run " << run;
    }
  }
}

/// The acceptance rule of recoverSparseFlights (stair_flights.cpp) for n fitted points.
bool passesSparseRule(const std::vector<PlaneOffset>& pts, double incl) {
  const SawtoothFit fit = fitSawtoothTilted(pts, incl, 0.05, 0.25, 0.15, 0.6, 0.075, 3.0 * M_PI / 180, M_PI / 180, 0.02,
                                            0.02, 200);
  const double n = static_cast<double>(std::min<std::size_t>(pts.size(), 200));
  return fit.ratio() <= std::min(0.75, 1.0 - 2.6 / std::sqrt(n));
}

TEST(StairSawtooth, TheSparseRuleTakesFlightsAndRefusesRampsAndScatter) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int stairs_taken = 0, ramps_taken = 0, scatter_taken = 0;
  const int draws = 20;
  for (int trial = 0; trial < draws; ++trial) {
    const double incl = (22.0 + 20.0 * u(rng)) * M_PI / 180.0;
    const double rise = 0.15 + 0.05 * u(rng);
    // A flight of 60 points, a fifth of them stray (a wall's strip, a rail) over the band.
    std::vector<PlaneOffset> flight = staircase(rise, rise / std::tan(incl), 12, 48, 0.016, 0.3, &rng);
    std::vector<PlaneOffset> ramp, scatter;
    std::normal_distribution<double> noise(0.0, 0.02);
    for (int k = 0; k < 12; ++k) flight.push_back({4.0 * u(rng), -0.15 + 0.3 * u(rng)});
    for (int k = 0; k < 40; ++k) {
      ramp.push_back({4.0 * u(rng), noise(rng)});
      scatter.push_back({4.0 * u(rng), -0.15 + 0.3 * u(rng)});
    }
    stairs_taken += passesSparseRule(flight, incl);
    ramps_taken += passesSparseRule(ramp, incl);
    scatter_taken += passesSparseRule(scatter, incl);
  }
  EXPECT_GE(stairs_taken, 15) << "of " << draws;
  EXPECT_EQ(ramps_taken, 0);
  EXPECT_EQ(scatter_taken, 0);
}

TEST(StairSawtooth, NoStaircaseIsTriedWhereNoRiserFits) {
  // At 2 deg a riser of 5 cm needs a 1.4 m tread: none in range, so the plane stands.
  std::vector<PlaneOffset> pts{{0.0, 0.01}, {1.0, -0.01}, {2.0, 0.0}};
  const SawtoothFit fit = fitSawtooth(pts, 2.0 * M_PI / 180.0, 0.05, 0.25, 0.15, 0.6, 0.09);
  EXPECT_EQ(fit.run_m, 0.0);
  EXPECT_DOUBLE_EQ(fit.ratio(), 1.0);
}

}  // namespace
}  // namespace planemap::compiler::detail
