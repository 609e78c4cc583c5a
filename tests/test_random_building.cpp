// The random buildings of `planemap-scenes random` (maps/src/random_building.cpp) span what
// issue 14 asks for, are the same for the same seed, and their ground truth agrees with an
// independent reading of it: a breadth-first search over the crossable connections for every
// query's reachability, the stairs' and ramps' dimensions from their solids.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <map>
#include <set>

#include "random_building.hpp"
#include "scene.hpp"

namespace planemap::scenes {
namespace {

constexpr int kSeeds = 200;

const std::vector<RandomBuilding>& buildings() {
  static const std::vector<RandomBuilding> all = [] {
    std::vector<RandomBuilding> v(kSeeds);
    for (int s = 0; s < kSeeds; ++s) {
      const Status st = generateRandomBuilding(static_cast<std::uint64_t>(s + 1), RandomBuildingConfig{}, &v[s]);
      EXPECT_TRUE(st.ok()) << "seed " << s + 1 << ": " << st.message();
    }
    return v;
  }();
  return all;
}

bool hasFeature(const RandomBuilding& b, const std::string& text) {
  for (const std::string& f : b.features) {
    if (f.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(RandomBuilding, TheSeedsSpanTheRangesOfTheIssue) {
  const RandomBuildingConfig cfg;
  std::set<int> storey_counts;
  std::set<std::string> formats, stair_kinds;
  double min_density = 1e9, max_density = 0, max_noise = 0, max_tilt = 0, max_offset = 0;
  double min_stair = 90, max_stair = 0, min_ramp = 90, max_ramp = 0;
  int open = 0, walled = 0, with_furniture = 0, with_platform = 0;
  for (int s = 0; s < kSeeds; ++s) {
    const RandomBuilding& b = buildings()[static_cast<std::size_t>(s)];
    const std::string what = "seed " + std::to_string(s + 1);
    const auto& st = b.scene.storeys;
    ASSERT_GE(st.size(), 1u) << what;
    ASSERT_LE(st.size(), 6u) << what;
    storey_counts.insert(static_cast<int>(st.size()));
    for (std::size_t k = 1; k < st.size(); ++k) {
      EXPECT_GE(st[k].z_m - st[k - 1].z_m, cfg.min_storey_height_m - 1e-9) << what;
      EXPECT_LE(st[k].z_m - st[k - 1].z_m, cfg.max_storey_height_m + 1e-9) << what;
    }
    for (const SlabSpec& slab : b.scene.slabs) {
      if (slab.storey < 0) continue;
      EXPECT_GE(slab.thickness_m, cfg.min_slab_m - 1e-9) << what << " " << slab.name;
      EXPECT_LE(slab.thickness_m, cfg.max_slab_m + 1e-9) << what << " " << slab.name;
    }
    for (const StairSpec& f : b.scene.stairs) {
      const double deg = std::atan2(f.rise_m, f.run_m) * 180 / M_PI;
      // Entrance stairs are a few steps; the cores' flights keep the configured ranges.
      if (f.name.rfind("entrance", 0) == 0) continue;
      EXPECT_GE(f.run_m, cfg.min_tread_m - 1e-9) << what << " " << f.name;
      EXPECT_LE(f.run_m, cfg.max_tread_m + 1e-9) << what << " " << f.name;
      EXPECT_GE(f.width_m, cfg.min_stair_width_m - 1e-9) << what << " " << f.name;
      EXPECT_LE(f.width_m, cfg.max_stair_width_m + 1e-9) << what << " " << f.name;
      EXPECT_LE(f.rise_m, cfg.max_riser_m + 1e-9) << what << " " << f.name;
      min_stair = std::min(min_stair, deg);
      max_stair = std::max(max_stair, deg);
    }
    for (const RampSpec& r : b.scene.ramps) {
      const double deg = std::atan2(r.rise_m, r.run_m) * 180 / M_PI;
      EXPECT_GE(deg, cfg.min_ramp_deg - 0.5) << what << " " << r.name;
      EXPECT_LE(deg, cfg.max_ramp_deg + 0.5) << what << " " << r.name;
      min_ramp = std::min(min_ramp, deg);
      max_ramp = std::max(max_ramp, deg);
    }
    for (const char* kind : {"straight", "dog-leg", "U-turn", "L-shaped", "switchback"}) {
      if (hasFeature(b, std::string(kind) + " stair")) stair_kinds.insert(kind);
    }
    open += hasFeature(b, "open") ? 1 : 0;
    walled += hasFeature(b, "walls") ? 1 : 0;
    with_furniture += b.scene.boxes.empty() ? 0 : 1;
    with_platform += hasFeature(b, "platform") ? 1 : 0;
    formats.insert(b.format);
    min_density = std::min(min_density, b.sample.density_per_m2);
    max_density = std::max(max_density, b.sample.density_per_m2);
    EXPECT_GE(b.sample.density_per_m2, cfg.min_density * (1 - 1e-9)) << what;
    EXPECT_LE(b.sample.density_per_m2, cfg.max_density * (1 + 1e-9)) << what;
    EXPECT_LE(b.sample.noise_m, cfg.max_noise_m + 1e-12) << what;
    max_noise = std::max(max_noise, b.sample.noise_m);
    const double tilt = std::acos(std::min(1.0, b.sample.cloud_from_scene.linear().col(2).z())) * 180 / M_PI;
    EXPECT_LE(tilt, cfg.max_tilt_deg + 1e-9) << what;
    max_tilt = std::max(max_tilt, tilt);
    const Vec3 t = b.sample.cloud_from_scene.translation();
    EXPECT_LE(t.head<2>().cwiseAbs().maxCoeff(), cfg.max_offset_m + 1e-9) << what;
    max_offset = std::max(max_offset, t.head<2>().norm());
    EXPECT_FALSE(b.sample.sensor_path.empty()) << what << ": a scan has a sensor path";
    EXPECT_FALSE(b.scene.queries.empty()) << what;
  }
  EXPECT_EQ(storey_counts, (std::set<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(formats, (std::set<std::string>{"pcd", "ply", "xyz"}));
  EXPECT_EQ(stair_kinds.size(), 5u) << "every kind of stair core appears";
  EXPECT_LT(min_stair, 24.0);
  EXPECT_GT(max_stair, 40.0);
  EXPECT_LT(min_ramp, 6.0);
  EXPECT_GT(max_ramp, 12.0);
  EXPECT_LT(min_density, 10.0);
  EXPECT_GT(max_density, 300.0);
  EXPECT_GT(max_noise, 0.02);
  EXPECT_GT(max_tilt, 2.0);
  EXPECT_GT(max_offset, 500.0);
  EXPECT_GT(open, 0);
  EXPECT_GT(walled, 0);
  EXPECT_GT(with_furniture, kSeeds / 2);
  EXPECT_GT(with_platform, 0);
}

TEST(RandomBuilding, TheSameSeedGivesTheSameBuilding) {
  RandomBuilding a, b, c;
  ASSERT_TRUE(generateRandomBuilding(7, {}, &a).ok());
  ASSERT_TRUE(generateRandomBuilding(7, {}, &b).ok());
  ASSERT_TRUE(generateRandomBuilding(8, {}, &c).ok());
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.scene.slabs.size(), b.scene.slabs.size());
  EXPECT_EQ(a.sample.density_per_m2, b.sample.density_per_m2);
  EXPECT_TRUE(a.sample.cloud_from_scene.isApprox(b.sample.cloud_from_scene, 0.0));
  EXPECT_NE(a.features, c.features);
}

/// The planes a query's start and goal stand on, and every plane reachable from the start
/// through crossable connections, by breadth-first search.
std::set<int> reachableFrom(const GroundTruth& t, int from) {
  std::map<int, std::vector<int>> next;
  for (const TruthConnection& c : t.connections) {
    if (!c.crossable) continue;
    next[c.plane_a].push_back(c.plane_b);
    next[c.plane_b].push_back(c.plane_a);
  }
  std::set<int> seen{from};
  std::deque<int> q{from};
  while (!q.empty()) {
    const int p = q.front();
    q.pop_front();
    for (int n : next[p]) {
      if (seen.insert(n).second) q.push_back(n);
    }
  }
  return seen;
}

TEST(RandomBuilding, TheTruthsReachabilityIsTheSearchOverCrossableConnections) {
  int reachable = 0, unreachable = 0, multi_storey = 0;
  for (int s = 0; s < 40; ++s) {
    const RandomBuilding& b = buildings()[static_cast<std::size_t>(s)];
    const std::string what = "seed " + std::to_string(s + 1);
    GroundTruth t;
    ASSERT_TRUE(computeGroundTruth(b.scene, &t).ok()) << what;
    ASSERT_EQ(t.queries.size(), b.scene.queries.size()) << what;
    // Named queries between every pair of storeys.
    std::set<std::pair<int, int>> pairs;
    for (const TruthQuery& q : t.queries) pairs.insert({std::min(q.start_storey, q.goal_storey), std::max(q.start_storey, q.goal_storey)});
    const int n = static_cast<int>(b.scene.storeys.size());
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) EXPECT_TRUE(pairs.count({i, j})) << what << ": no query from storey " << i << " to " << j;
    }
    for (const TruthQuery& q : t.queries) {
      const int a = truthPlaneAt(t, q.start.head<3>()), g = truthPlaneAt(t, q.goal.head<3>());
      ASSERT_GE(a, 0) << what << " " << q.name;
      ASSERT_GE(g, 0) << what << " " << q.name;
      EXPECT_EQ(q.reachable, reachableFrom(t, a).count(g) == 1) << what << " " << q.name;
      if (q.reachable) {
        ++reachable;
        ASSERT_FALSE(q.planes.empty()) << what << " " << q.name;
        EXPECT_EQ(q.planes.front(), a) << what << " " << q.name;
        EXPECT_EQ(q.planes.back(), g) << what << " " << q.name;
        // Consecutive planes of the sequence share a crossable connection.
        for (std::size_t k = 1; k < q.planes.size(); ++k) {
          bool joined = false;
          for (const TruthConnection& c : t.connections) {
            joined |= c.crossable && ((c.plane_a == q.planes[k - 1] && c.plane_b == q.planes[k]) ||
                                      (c.plane_b == q.planes[k - 1] && c.plane_a == q.planes[k]));
          }
          EXPECT_TRUE(joined) << what << " " << q.name << ": planes " << q.planes[k - 1] << " and " << q.planes[k];
        }
        multi_storey += q.start_storey != q.goal_storey ? 1 : 0;
      } else {
        ++unreachable;
        EXPECT_TRUE(q.planes.empty()) << what << " " << q.name;
      }
    }
    // A crossable connection's planes are no steeper than the robot climbs.
    for (const TruthConnection& c : t.connections) {
      if (!c.crossable) {
        EXPECT_FALSE(c.why.empty()) << what;
        continue;
      }
      for (int p : {c.plane_a, c.plane_b}) EXPECT_LE(t.planes[static_cast<std::size_t>(p)].inclination_deg, TruthRobot{}.max_slope_deg + 1e-6) << what;
    }
  }
  EXPECT_GT(reachable, 40);
  EXPECT_GT(multi_storey, 20);
  EXPECT_GT(unreachable, 0) << "some buildings have a storey the robot cannot reach (a flight too steep)";
}

TEST(RandomBuilding, AScanSeesFromItsPathAndLandsInTheCloudsFrame) {
  RandomBuildingConfig cfg;
  cfg.max_points = 150000;
  RandomBuilding b;
  ASSERT_TRUE(generateRandomBuilding(3, cfg, &b).ok());
  GroundTruth t;
  ASSERT_TRUE(computeGroundTruth(b.scene, &t).ok());
  std::vector<Eigen::Vector3f> pts;
  SampleStats stats;
  ASSERT_TRUE(sampleScene(b.scene, b.sample, &pts, &t, &stats).ok());
  ASSERT_GT(pts.size(), 1000u);
  EXPECT_LT(pts.size(), 2 * cfg.max_points);
  EXPECT_GT(stats.occluded, 0u) << "walls and slabs hide part of the building";
  EXPECT_LT(stats.occluded, stats.candidates);
  // Undo the cloud's frame: the points lie in the building's box (outliers included, which
  // are scattered inside it), give or take the noise.
  Eigen::AlignedBox3d box;
  for (const SlabSpec& s : b.scene.slabs) {
    for (const Vec2& p : s.polygon) box.extend(Vec3(p.x(), p.y(), s.z_m)), box.extend(Vec3(p.x(), p.y(), s.z_m - s.thickness_m));
  }
  const Isometry3 scene_from_cloud = b.sample.cloud_from_scene.inverse();
  int outside = 0;
  for (const auto& p : pts) {
    const Vec3 q = scene_from_cloud * p.cast<double>();
    outside += box.exteriorDistance(q) > 3.0 ? 1 : 0;  // walls and rails rise above the roof slab's top; 3 m is a margin
  }
  EXPECT_EQ(outside, 0);
  for (const TruthPlane& p : t.planes) {
    EXPECT_GE(p.observed_fraction, 0.0);
    EXPECT_LE(p.observed_fraction, 1.0);
  }
}

}  // namespace
}  // namespace planemap::scenes
