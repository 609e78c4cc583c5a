#pragma once
// Stair cores of a random building: the flights, landings, shaft walls and the openings they
// need in the slabs above, for every storey. Internal to the random-building generator.
#include <string>
#include <vector>

#include "scene.hpp"

namespace planemap::scenes {

/// A core's local frame in the building's plan: the core's front (where its flights start,
/// facing the building's interior) at local x = 0, its shaft at local x > 0, across it y >= 0.
/// The axes may form a reflection; only points and directions are mapped.
struct CoreFrame {
  Vec2 origin = Vec2::Zero();
  Vec2 ex = Vec2::UnitX(), ey = Vec2::UnitY();
  Vec2 world(double x, double y) const { return origin + x * ex + y * ey; }
  double yawDeg(double dx, double dy) const {
    const Vec2 d = dx * ex + dy * ey;
    return std::atan2(d.y(), d.x()) * 180.0 / M_PI;
  }
  Vec2List rect(double x0, double y0, double x1, double y1) const {
    return {world(x0, y0), world(x1, y0), world(x1, y1), world(x0, y1)};
  }
};

struct StairCore {
  enum class Kind { kStraight, kDogleg, kUturn, kLShaped, kSwitchback };
  Kind kind = Kind::kDogleg;
  std::string name;
  double width_m = 1.2;     ///< flight width [m]
  double tread_m = 0.28;    ///< [m]
  double riser_m = 0.17;    ///< riser height, storey height / risers [m]
  int risers = 18;          ///< per storey
  double gap_m = 0.2;       ///< between the two lanes of a dog-leg, U-turn or switchback [m]
  double landing_m = 1.2;   ///< depth of a half or quarter landing [m]
  double aisle_m = 1.2;     ///< a straight core's walkway beside its flight [m]
  double landing_thickness_m = 0.2;
  double wall_thickness_m = 0.15;
  bool walls = false;       ///< between walls (else open, with handrails)

  int legs() const;                    ///< flights per storey
  int legRisers() const { return risers / legs(); }
  double legLength() const { return (legRisers() - 1) * tread_m; }  ///< first to last riser [m]
  double lengthX() const;              ///< the shaft's extent from the front [m]
  double widthY() const;               ///< the core's extent across [m]
  double frontLandingDepth() const;    ///< a switchback's landings reach this far in front of x = 0 [m]
  double inclinationDeg() const { return std::atan2(riser_m, tread_m) * 180.0 / M_PI; }
  static const char* kindName(Kind k);
};

/// Draws a core's kind and dimensions for storeys `storey_height_m` apart.
struct RandomBuildingConfig;
class Random;
StairCore randomCore(Random& rng, const RandomBuildingConfig& config, double storey_height_m, const std::string& name);

/// Adds the core's flights, landings and walls between every pair of consecutive storeys
/// (floors at storey_z), appends the openings it needs to `holes[k]` (the slab of storey k),
/// and the scan positions along its flights and landings to `sensors`.
void addCore(const StairCore& core, const CoreFrame& frame, const std::vector<double>& storey_z, double sensor_height_m,
             Scene* scene, std::vector<std::vector<Vec2List>>* holes, Vec3List* sensors);

}  // namespace planemap::scenes
