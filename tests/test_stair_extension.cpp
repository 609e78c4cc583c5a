// Flights that stopped short of their ends take the rest of their staircase from the clutter:
// a staircase of known steps whose lowest treads were left in the clutter, with clutter beside
// it and above it that is not on it.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "plane_fit.hpp"
#include "planemap/compiler/config.hpp"
#include "stair_shapes.hpp"

namespace planemap::compiler {
namespace {

constexpr double kRise = 0.17, kRun = 0.28, kWidth = 1.2, kSpacing = 0.05;
constexpr int kSteps = 10;

struct Scene {
  AnalysedCloud cloud;
  ClassifiedPlanes planes;
  std::set<int> lower;  // the points of the steps left in the clutter (the oracle)
  std::set<int> junk;   // clutter that is not on the staircase
};

/// Steps 0..kSteps-1 rising along +x (tread k at height (k+1) rise over x in [k run, (k+1) run),
/// its riser at x = k run), points every kSpacing with 5 mm noise. Steps below `first_kept` go to
/// the clutter, steps in `missing` are not scanned at all. Clutter beside the flight (1 m off its
/// side, at tread heights) and above it (0.5 m over its treads) is added too.
Scene scene(int first_kept, const std::set<int>& missing) {
  Scene s;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.005);
  PlaneCandidate flight;
  auto add = [&](double x, double y, double z) {
    s.cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z + noise(rng)));
    return static_cast<int>(s.cloud.points.size() - 1);
  };
  for (int k = 0; k < kSteps; ++k) {
    if (missing.count(k)) continue;
    std::vector<int> step;
    for (double y = 0.0; y <= kWidth; y += kSpacing) {
      for (double x = k * kRun; x < (k + 1) * kRun; x += kSpacing) step.push_back(add(x, y, (k + 1) * kRise));
      for (double z = k * kRise + kSpacing; z < (k + 1) * kRise; z += kSpacing) step.push_back(add(k * kRun, y, z));
    }
    for (int i : step) {
      if (k < first_kept) {
        s.planes.clutter.push_back(i);
        s.lower.insert(i);
      } else {
        flight.indices.push_back(i);
      }
    }
  }
  for (int k = 0; k < 3; ++k) {  // a shelf beside the flight, at its lowest treads' heights
    for (double x = k * kRun; x < (k + 1) * kRun; x += kSpacing) {
      for (double y = kWidth + 1.0; y < kWidth + 1.3; y += kSpacing) s.junk.insert(add(x, y, (k + 1) * kRise));
    }
  }
  for (double x = -1.0; x < 0.0; x += kSpacing) {  // a rail's foot 0.5 m over the floor before the flight
    s.junk.insert(add(x, 0.5 * kWidth, 0.5));
  }
  for (int i : s.junk) s.planes.clutter.push_back(i);
  detail::fitPlane(s.cloud, &flight);
  flight.kind = PlaneKind::kStair;
  s.planes.traversable.push_back(flight);
  return s;
}

TEST(StairExtension, AFlightTakesItsLowerStepsFromTheClutterAndNothingElse) {
  Scene s = scene(3, {});
  ASSERT_GT(s.lower.size(), 100u);
  EXPECT_EQ(detail::extendFlightsAlongTheirStaircases(s.cloud, StairConfig{}, 0, &s.planes), 1);
  const std::set<int> flight(s.planes.traversable[0].indices.begin(), s.planes.traversable[0].indices.end());
  int lower_taken = 0;
  for (int i : s.lower) lower_taken += flight.count(i) ? 1 : 0;
  EXPECT_GE(lower_taken, static_cast<int>(0.95 * static_cast<double>(s.lower.size())));
  for (int i : s.junk) EXPECT_EQ(flight.count(i), 0u) << "clutter off the staircase joined the flight";
  // What the flight took left the clutter; the rest stayed.
  for (int i : s.planes.clutter) EXPECT_EQ(flight.count(i), 0u);
  EXPECT_EQ(s.planes.clutter.size() + static_cast<std::size_t>(lower_taken), s.lower.size() + s.junk.size());
}

TEST(StairExtension, AStaircaseBeyondAGapOfMoreThanAStepAndAHalfIsNotTaken) {
  // Steps 0 and 1 in the clutter, 2 to 4 not scanned: a gap of three steps.
  Scene s = scene(5, {2, 3, 4});
  detail::extendFlightsAlongTheirStaircases(s.cloud, StairConfig{}, 0, &s.planes);
  const std::set<int> flight(s.planes.traversable[0].indices.begin(), s.planes.traversable[0].indices.end());
  for (int i : s.lower) EXPECT_EQ(flight.count(i), 0u);
  // One missing step is bridged.
  Scene t = scene(3, {2});
  detail::extendFlightsAlongTheirStaircases(t.cloud, StairConfig{}, 0, &t.planes);
  const std::set<int> flight_t(t.planes.traversable[0].indices.begin(), t.planes.traversable[0].indices.end());
  int taken = 0;
  for (int i : t.lower) taken += flight_t.count(i) ? 1 : 0;
  EXPECT_GE(taken, static_cast<int>(0.95 * static_cast<double>(t.lower.size())));
}

TEST(StairExtension, ClutterAtALevelPlanesHeightBesideItIsNotTaken) {
  // Steps 0-2 in the clutter, and a level plane (a landing's edge, say) at step 1's tread height
  // right beside that tread: the tread's points next to it are the level plane's, the rest of
  // the three steps the flight's.
  Scene s = scene(3, {});
  PlaneCandidate level;
  level.kind = PlaneKind::kFloor;
  for (double x = kRun; x < 2 * kRun; x += kSpacing) {
    for (double y = kWidth + kSpacing; y < kWidth + 1.0; y += kSpacing) {
      s.cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(2 * kRise));
      level.indices.push_back(static_cast<int>(s.cloud.points.size() - 1));
    }
  }
  detail::fitPlane(s.cloud, &level);
  s.planes.traversable.insert(s.planes.traversable.begin(), level);
  detail::extendFlightsAlongTheirStaircases(s.cloud, StairConfig{}, 1, &s.planes);
  const std::set<int> flight(s.planes.traversable[1].indices.begin(), s.planes.traversable[1].indices.end());
  int beside = 0, away = 0, away_taken = 0;
  for (int i : s.lower) {
    const Eigen::Vector3f& p = s.cloud.points[static_cast<std::size_t>(i)];
    const bool on_step1_tread = p.x() >= kRun && p.x() < 2 * kRun && std::abs(p.z() - 2 * kRise) < 0.02;
    if (on_step1_tread && p.y() > kWidth - 0.08) {  // within 0.1 m of the level plane's first row
      ++beside;
      EXPECT_EQ(flight.count(i), 0u) << "a point beside the level plane at its height joined the flight";
    } else if (!on_step1_tread) {
      ++away;
      away_taken += flight.count(i) ? 1 : 0;
    }
  }
  EXPECT_GT(beside, 5);
  EXPECT_GE(away_taken, static_cast<int>(0.95 * away));
}

TEST(StairExtension, AFlatPlaneIsNotAStaircaseToExtend) {
  Scene s = scene(3, {});
  // The flight's points flattened onto its plane: no sawtooth.
  for (int i : s.planes.traversable[0].indices) {
    Eigen::Vector3f& p = s.cloud.points[static_cast<std::size_t>(i)];
    p.z() = static_cast<float>(p.x() * kRise / kRun + 0.5 * kRise);
  }
  detail::fitPlane(s.cloud, &s.planes.traversable[0]);
  EXPECT_EQ(detail::extendFlightsAlongTheirStaircases(s.cloud, StairConfig{}, 0, &s.planes), 0);
}

}  // namespace
}  // namespace planemap::compiler
