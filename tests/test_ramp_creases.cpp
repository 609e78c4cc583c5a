// The crease stage against a ramp whose width is known: a floor and a 1 m wide ramp rising
// from it, where the ramp was handed the floor's points along the whole crease line (as region
// growing does), 0.7 m past each of its sides.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planemap/compiler/config.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

constexpr double kSpacing = 0.05;      // point spacing [m]
constexpr double kHalfWidth = 0.5;     // the ramp's half width [m]
constexpr double kSlope = 0.14;        // rise over run (8 deg)
constexpr double kStripHalfM = 0.3;    // the crease strip handed to the ramp: |x| below this ...
constexpr double kStripSideM = 1.2;    // ... and |y| below this [m]

struct Scene {
  AnalysedCloud cloud;
  ClassifiedPlanes planes;  // 0: the floor, 1: the ramp
  int true_ramp_points = 0;
};

void fit(const AnalysedCloud& cloud, PlaneCandidate* p) {
  Vec3 mean = Vec3::Zero();
  for (int i : p->indices) mean += cloud.points[static_cast<std::size_t>(i)].cast<double>();
  mean /= static_cast<double>(p->indices.size());
  p->centroid = mean;
}

/// The floor z = 0 over x in [-4, 4], y in [-3, 3] except under the ramp (x > 0, |y| < 0.5),
/// the ramp z = slope x over x in [0, 4], |y| < 0.5; Gaussian noise of `noise_m` on z.
Scene scene(double noise_m, unsigned seed) {
  Scene s;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  PlaneCandidate floor, ramp;
  floor.kind = PlaneKind::kFloor;
  floor.normal = Vec3::UnitZ();
  floor.rms_m = noise_m;
  ramp.kind = PlaneKind::kRamp;
  ramp.normal = Vec3(-kSlope, 0.0, 1.0).normalized();
  ramp.inclination_rad = std::atan(kSlope);
  const int n = static_cast<int>(std::lround(4.0 / kSpacing));
  for (int i = -n; i <= n; ++i) {
    for (int j = -60; j <= 60; ++j) {
      const double x = i * kSpacing, y = j * kSpacing;
      const bool on_ramp = x >= 0.0 && std::abs(y) < kHalfWidth;
      const double z = (on_ramp ? kSlope * x : 0.0) + noise(rng);
      const int index = static_cast<int>(s.cloud.points.size());
      s.cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      if (on_ramp) {
        ramp.indices.push_back(index);
        ++s.true_ramp_points;
      } else if (std::abs(x) < kStripHalfM && std::abs(y) < kStripSideM) {
        ramp.indices.push_back(index);  // the crease strip, past the ramp's sides
      } else {
        floor.indices.push_back(index);
      }
    }
  }
  fit(s.cloud, &floor);
  fit(s.cloud, &ramp);
  s.planes.traversable = {floor, ramp};
  return s;
}

bool onRamp(const Eigen::Vector3f& p) { return p.x() >= 0.0f && std::abs(p.y()) < kHalfWidth; }

TEST(RampCreases, TheRampKeepsTheCreaseOnlyOverItsWidthAndTheFloorGetsTheRest) {
  for (const double noise : {0.0, 0.01, 0.02}) {
    Scene s = scene(noise, 7);
    const std::size_t floor_before = s.planes.traversable[0].indices.size();
    const std::size_t ramp_before = s.planes.traversable[1].indices.size();
    const CreaseConfig config;
    const int taken = trimRampCreases(s.cloud, config, 0.15, &s.planes);
    const PlaneCandidate& floor = s.planes.traversable[0];
    const PlaneCandidate& ramp = s.planes.traversable[1];
    EXPECT_EQ(ramp_before - ramp.indices.size(), static_cast<std::size_t>(taken)) << "noise " << noise;
    // Every point of the true ramp stays; of the strip, only points within the margin (and a
    // spacing) of the ramp's sides.
    int true_kept = 0;
    for (int i : ramp.indices) {
      const Eigen::Vector3f& p = s.cloud.points[static_cast<std::size_t>(i)];
      if (onRamp(p)) {
        ++true_kept;
      } else if (std::abs(p.z()) < std::max(config.min_height_m, config.noise_factor * noise)) {  // a crease point
        EXPECT_LE(std::abs(p.y()), kHalfWidth + config.margin_m + 2 * kSpacing)
            << "noise " << noise << ": a crease point " << std::abs(p.y()) - kHalfWidth << " m past the ramp's side stayed";
      }
    }
    EXPECT_EQ(true_kept, s.true_ramp_points) << "noise " << noise;
    // The strip past the sides went to the floor, whose points surround it.
    EXPECT_GT(taken, 0);
    EXPECT_EQ(floor.indices.size(), floor_before + static_cast<std::size_t>(taken)) << "noise " << noise;
    EXPECT_NEAR(ramp.inclination_rad, std::atan(kSlope), 1.0 * M_PI / 180.0) << "noise " << noise;
  }
}

TEST(RampCreases, AClearRampIsLeftAlone) {
  Scene s = scene(0.01, 3);
  // Give the strip back to the floor: the ramp then holds only its own points.
  PlaneCandidate& floor = s.planes.traversable[0];
  PlaneCandidate& ramp = s.planes.traversable[1];
  std::vector<int> own;
  for (int i : ramp.indices) (onRamp(s.cloud.points[static_cast<std::size_t>(i)]) ? own : floor.indices).push_back(i);
  ramp.indices = own;
  const std::size_t floor_size = floor.indices.size();
  EXPECT_EQ(trimRampCreases(s.cloud, CreaseConfig{}, 0.15, &s.planes), 0);
  EXPECT_EQ(s.planes.traversable[1].indices.size(), own.size());
  EXPECT_EQ(s.planes.traversable[0].indices.size(), floor_size);
}

TEST(RampCreases, StairsAndParallelPlanesAreNotTouched) {
  Scene s = scene(0.01, 5);
  s.planes.traversable[1].kind = PlaneKind::kStair;  // only ramps are trimmed
  EXPECT_EQ(trimRampCreases(s.cloud, CreaseConfig{}, 0.15, &s.planes), 0);
  Scene t = scene(0.01, 5);
  t.planes.traversable[1].normal = Vec3::UnitZ();  // no crease between parallel planes
  EXPECT_EQ(trimRampCreases(t.cloud, CreaseConfig{}, 0.15, &t.planes), 0);
}

}  // namespace
}  // namespace planemap::compiler
