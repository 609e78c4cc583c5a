#pragma once
// Random buildings for the generalisation sweep: storeys with ceilings, stair cores of every
// common kind (straight, dog-leg with a half landing, U-turn, L-shaped, switchback), ramps and
// a platform, rooms and corridors with doors, furniture and clutter, sampled as a scan sees
// them (a sensor path through the building, occlusion, noise, outliers) in a tilted cloud far
// from the origin. The ground truth of the scene says which storeys a robot with the default
// configuration can reach from which.
#include <cstdint>
#include <string>
#include <vector>

#include "scene.hpp"

namespace planemap::scenes {

/// The ranges a random building is drawn from. Defaults span what the compiler must handle.
struct RandomBuildingConfig {
  int min_storeys = 1, max_storeys = 6;
  double min_storey_height_m = 2.6, max_storey_height_m = 4.5;  ///< floor to floor [m]
  double min_slab_m = 0.15, max_slab_m = 0.4;                   ///< slab thickness [m]
  double min_stair_deg = 20.0, max_stair_deg = 45.0;            ///< flight inclination [deg]
  double min_tread_m = 0.22, max_tread_m = 0.35;                ///< tread depth [m]
  double max_riser_m = 0.22;                                    ///< risers above this are made shallower by more treads... [m]
  double min_stair_width_m = 0.8, max_stair_width_m = 3.0;      ///< [m]
  double min_ramp_deg = 3.0, max_ramp_deg = 15.0;               ///< [deg]
  double min_door_m = 0.8, max_door_m = 1.2;                    ///< interior doors [m]
  double min_density = 3.0, max_density = 1000.0;               ///< sampling density, log-uniform [points/m^2]
  std::size_t max_points = 2000000;  ///< the density is lowered so the expected cloud stays under this
  double max_noise_m = 0.03;         ///< Gaussian noise sigma, uniform in [0, this] [m]
  double max_outlier_fraction = 0.01;
  double max_tilt_deg = 3.0;         ///< the cloud's up is this far from gravity at most [deg]
  double max_offset_m = 2000.0;      ///< the cloud lies this far from the origin at most [m]
};

struct RandomBuilding {
  Scene scene;           ///< geometry, storeys and queries in the scene's frame (z up)
  SampleConfig sample;   ///< density, noise, sensor path, outliers and the cloud's frame
  std::string format;    ///< the cloud file's format: pcd, ply or xyz
  std::vector<std::string> features;  ///< what it holds, for reports ("dog-leg stair, walls", ...)
};

/// Draws building number `seed`. The same seed gives the same building on every platform.
Status generateRandomBuilding(std::uint64_t seed, const RandomBuildingConfig& config, RandomBuilding* out);

/// The area of every surface the sampler covers (tops, undersides, sides of every element)
/// [m^2]; a cloud holds about density times this, before occlusion.
double sceneSurfaceArea(const Scene& scene);

}  // namespace planemap::scenes
