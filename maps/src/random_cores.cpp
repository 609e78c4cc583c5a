// Stair cores: per storey, the flights of the core's kind rise from the storey's floor at the
// core's front (local x = 0) to the next storey's floor, turning on landings between:
//   straight    one flight; it arrives at the back of the core, and an aisle beside it leads
//               back to the front, where the next storey's flight starts
//   dog-leg     two flights side by side, joined by a half landing at the back
//   U-turn      the same round an open well as wide as a flight
//   switchback  four flights, a landing at the back, one at the front, one at the back
//   L-shaped    two flights at right angles, joined by a quarter landing
// Each storey's flights stand over the ones below: the slab above has an opening over them.
#include "random_cores.hpp"

#include <algorithm>
#include <cmath>

#include "random_building.hpp"
#include "scene_geometry.hpp"
#include "scene_random.hpp"

namespace planemap::scenes {

int StairCore::legs() const {
  switch (kind) {
    case Kind::kStraight: return 1;
    case Kind::kSwitchback: return 4;
    default: return 2;
  }
}

double StairCore::lengthX() const {
  if (kind == Kind::kLShaped) return legLength() + landing_m;
  return legLength() + landing_m;
}

double StairCore::widthY() const {
  switch (kind) {
    case Kind::kStraight: return width_m + wall_thickness_m + aisle_m;
    case Kind::kLShaped: return landing_m + (risers - legRisers() - 1) * tread_m;
    default: return 2.0 * width_m + gap_m;
  }
}

double StairCore::frontLandingDepth() const { return kind == Kind::kSwitchback ? landing_m : 0.0; }

const char* StairCore::kindName(Kind k) {
  switch (k) {
    case Kind::kStraight: return "straight";
    case Kind::kDogleg: return "dog-leg";
    case Kind::kUturn: return "U-turn";
    case Kind::kLShaped: return "L-shaped";
    case Kind::kSwitchback: return "switchback";
  }
  return "?";
}

StairCore randomCore(Random& rng, const RandomBuildingConfig& config, double storey_height_m, const std::string& name) {
  StairCore c;
  c.name = name;
  const double pick = rng.uniform();
  c.kind = pick < 0.2    ? StairCore::Kind::kStraight
           : pick < 0.5  ? StairCore::Kind::kDogleg
           : pick < 0.65 ? StairCore::Kind::kUturn
           : pick < 0.8  ? StairCore::Kind::kLShaped
                         : StairCore::Kind::kSwitchback;
  if (c.kind == StairCore::Kind::kSwitchback && storey_height_m < 3.4) c.kind = StairCore::Kind::kDogleg;
  const double alpha = rng.uniform(config.min_stair_deg, config.max_stair_deg) * M_PI / 180.0;
  c.tread_m = rng.uniform(config.min_tread_m, config.max_tread_m);
  if (c.tread_m * std::tan(alpha) > config.max_riser_m) {
    c.tread_m = std::max(config.min_tread_m, config.max_riser_m / std::tan(alpha));
  }
  const double riser = c.tread_m * std::tan(alpha);
  const int m = c.legs();
  // Whole risers per leg, rounded up so that no riser exceeds the one drawn (nor max_riser_m).
  c.risers = std::max(4 * m, static_cast<int>(std::ceil(storey_height_m / riser / m - 1e-9)) * m);
  c.riser_m = storey_height_m / c.risers;
  c.width_m = rng.chance(0.75) ? rng.uniform(config.min_stair_width_m, std::min(1.8, config.max_stair_width_m))
                               : rng.uniform(std::min(1.8, config.max_stair_width_m), config.max_stair_width_m);
  c.walls = rng.chance(0.5);
  c.gap_m = c.kind == StairCore::Kind::kUturn ? rng.uniform(0.8, 2.0) : (c.walls ? rng.uniform(0.15, 0.3) : rng.uniform(0.2, 0.4));
  c.landing_m = std::max(c.width_m, 1.0) + rng.uniform(0.0, 0.6);
  c.aisle_m = rng.uniform(1.0, 1.6);
  c.landing_thickness_m = rng.uniform(0.15, 0.25);
  c.wall_thickness_m = rng.uniform(0.1, 0.2);
  return c;
}

namespace {

class CoreBuilder {
 public:
  CoreBuilder(const StairCore& core, const CoreFrame& frame, double sensor_h, Scene* scene, Vec3List* sensors)
      : c_(core), f_(frame), sh_(sensor_h), scene_(scene), sensors_(sensors) {}

  /// A flight starting at local (x, y) at height z, ascending along local (dx, dy).
  void flight(const std::string& name, double x, double y, double z, double dx, double dy, int steps) {
    StairSpec s;
    s.name = name;
    const Vec2 p = f_.world(x, y);
    s.start = Vec3(p.x(), p.y(), z);
    s.yaw_deg = f_.yawDeg(dx, dy);
    s.steps = steps;
    s.rise_m = c_.riser_m;
    s.run_m = c_.tread_m;
    s.width_m = c_.width_m;
    s.handrails = !c_.walls;
    scene_->stairs.push_back(s);
    const double len = stairLength(s);
    for (double d = 0.0; d <= len + 1e-9; d += 0.8) {
      const Vec2 q = f_.world(x + d * dx, y + d * dy);
      sensors_->emplace_back(q.x(), q.y(), z + stairTop(s, d) + sh_);
    }
  }

  void landing(const std::string& name, double x0, double y0, double x1, double y1, double z) {
    SlabSpec s;
    s.name = name;
    s.polygon = f_.rect(x0, y0, x1, y1);
    s.z_m = z;
    s.thickness_m = c_.landing_thickness_m;
    scene_->slabs.push_back(s);
    sensor(0.5 * (x0 + x1), 0.5 * (y0 + y1), z);
  }

  void wall(const std::string& name, double x0, double y0, double x1, double y1, double z, double h, double t) {
    WallSpec w;
    w.name = name;
    w.from = f_.world(x0, y0);
    w.to = f_.world(x1, y1);
    w.z_m = z;
    w.height_m = h;
    w.thickness_m = t;
    scene_->walls.push_back(w);
  }

  void sensor(double x, double y, double floor_z) {
    const Vec2 q = f_.world(x, y);
    sensors_->emplace_back(q.x(), q.y(), floor_z + sh_);
  }

 private:
  const StairCore& c_;
  const CoreFrame& f_;
  double sh_;
  Scene* scene_;
  Vec3List* sensors_;
};

}  // namespace

void addCore(const StairCore& c, const CoreFrame& f, const std::vector<double>& storey_z, double sensor_h, Scene* scene,
             std::vector<std::vector<Vec2List>>* holes, Vec3List* sensors) {
  CoreBuilder b(c, f, sensor_h, scene, sensors);
  const double w = c.width_m, r = c.tread_m, rho = c.riser_m, tw = c.wall_thickness_m;
  const double L = c.legLength(), X = c.lengthX(), W = c.widthY();
  const int nl = c.legRisers();
  for (std::size_t k = 0; k + 1 < storey_z.size(); ++k) {
    const double z = storey_z[k], h = storey_z[k + 1] - z;
    const std::string p = c.name + "_s" + std::to_string(k);
    Vec2List hole;
    switch (c.kind) {
      case StairCore::Kind::kStraight: {
        b.flight(p + "_flight", 0.0, w / 2, z, 1.0, 0.0, c.risers);
        hole = f.rect(0.0, 0.0, L, w);
        if (c.walls) {
          b.wall(p + "_wall_side", 0.0, -tw / 2, X, -tw / 2, z, h, tw);
          b.wall(p + "_wall_aisle", 0.0, w + tw / 2, L, w + tw / 2, z, h, tw);
          b.wall(p + "_wall_back", X + tw / 2, -tw, X + tw / 2, W, z, h, tw);
        }
        b.sensor(L + 0.5 * (X - L), W / 2, z + h);            // the back, where it arrives
        b.sensor(L / 2, w + tw + c.aisle_m / 2, z + h);      // the aisle back to the front
        break;
      }
      case StairCore::Kind::kLShaped: {
        const int n0 = nl, n1 = c.risers - nl;
        const double q = c.landing_m, L1 = (n1 - 1) * r;
        b.flight(p + "_flight_a", 0.0, w / 2, z, 1.0, 0.0, n0);
        b.landing(p + "_landing", L, 0.0, L + q, q, z + n0 * rho);
        b.flight(p + "_flight_b", L + q - w / 2, q, z + n0 * rho, 0.0, 1.0, n1);
        for (const auto& [x, y] : std::vector<std::pair<double, double>>{
                 {0, 0}, {L + q, 0}, {L + q, q + L1}, {L + q - w, q + L1}, {L + q - w, q}, {L, q}, {L, w}, {0, w}}) {
          hole.push_back(f.world(x, y));
        }
        if (c.walls) {
          b.wall(p + "_wall_a_out", 0.0, -tw / 2, L + q, -tw / 2, z, h, tw);
          b.wall(p + "_wall_b_out", L + q + tw / 2, 0.0, L + q + tw / 2, q + L1, z, h, tw);
          b.wall(p + "_wall_a_in", 0.0, w + tw / 2, L, w + tw / 2, z, h, tw);
          b.wall(p + "_wall_b_in", L + q - w - tw / 2, q, L + q - w - tw / 2, q + L1, z, h, tw);
        }
        b.sensor(L + q - w / 2, q + L1 + 0.8, z + h);   // where it arrives
        b.sensor(0.5 * (L + q - w), 0.5 * (w + q + L1), z + h);  // inside the L
        break;
      }
      default: {  // two lanes: dog-leg, U-turn, switchback
        const double g = c.gap_m, fl = c.frontLandingDepth();
        for (int j = 0; j < c.legs(); ++j) {
          const double zf = z + j * nl * rho, zt = zf + nl * rho;
          const std::string leg = p + "_flight" + std::to_string(j);
          if (j % 2 == 0) {
            b.flight(leg, 0.0, w / 2, zf, 1.0, 0.0, nl);
            b.landing(p + "_landing" + std::to_string(j), L, 0.0, X, W, zt);
          } else {
            b.flight(leg, L, w + g + w / 2, zf, -1.0, 0.0, nl);
            if (j + 1 < c.legs()) b.landing(p + "_landing" + std::to_string(j), -fl, 0.0, 0.0, W, zt);
          }
        }
        hole = f.rect(0.0, 0.0, X, W);
        if (c.walls) {
          b.wall(p + "_wall_side0", -fl, -tw / 2, X, -tw / 2, z, h, tw);
          b.wall(p + "_wall_side1", -fl, W + tw / 2, X, W + tw / 2, z, h, tw);
          b.wall(p + "_wall_back", X + tw / 2, -tw, X + tw / 2, W + tw, z, h, tw);
          if (c.kind != StairCore::Kind::kUturn) b.wall(p + "_newel", 0.0, w + g / 2, L, w + g / 2, z, h, g);
        }
        break;
      }
    }
    (*holes)[k + 1].push_back(hole);
  }
}

}  // namespace planemap::scenes
