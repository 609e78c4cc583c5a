// A random building, storey by storey. The plan along x: a stair zone (the core and a lobby in
// front of it), the rooms zone (a corridor with rooms on one or both sides, doors onto it),
// and, in longer buildings, a second stair zone at the other end. Every storey repeats the
// plan under its own ceiling (the next slab, or the roof); the ground floor opens through an
// entrance door onto a yard below it, reached by a ramp or a short stair, and the yard may
// hold a platform with its own ramp. Queries join every pair of places (the yard, each storey,
// the platform).
#include "random_building.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "random_cores.hpp"
#include "scene_geometry.hpp"
#include "scene_random.hpp"

namespace planemap::scenes {
namespace {

struct Rect {
  double x0, y0, x1, y1;
  Vec2List polygon() const { return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)}; }
  Vec2 centre() const { return Vec2(0.5 * (x0 + x1), 0.5 * (y0 + y1)); }
  bool overlaps(const Rect& o, double margin) const {
    return x0 < o.x1 + margin && o.x0 < x1 + margin && y0 < o.y1 + margin && o.y0 < y1 + margin;
  }
};

struct StairZone {
  StairCore core;
  CoreFrame frame;
  Rect zone;           ///< the whole zone in the plan
  Vec2 lobby_centre;   ///< in front of the core, clear of it
};

/// A place a query may start or end at: where, on which storey (-1: not a storey's floor).
struct Place {
  std::string name;
  Vec3 position;
  int storey;
};

class Builder {
 public:
  Builder(std::uint64_t seed, const RandomBuildingConfig& config, RandomBuilding* out)
      : rng_(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull), cfg_(config), out_(out), scene_(out->scene) {}

  Status build(std::uint64_t seed);

 private:
  void wallWithDoors(const std::string& name, Vec2 a, Vec2 b, double z, double h, double t,
                     const std::vector<std::pair<double, double>>& doors);
  void storeyInterior(int k, double z);
  void furnishRoom(int k, double z, const Rect& room, const Vec2& door, std::vector<Rect>* taken);
  void chooseEntrance();
  void yard();
  void queries();
  void sensor(double x, double y, double z) { out_->sample.sensor_path.emplace_back(x, y, z + sensor_h_); }
  void box(const std::string& name, const Rect& r, double z0, double z1) {
    scene_.boxes.push_back(BoxSpec{name, Vec3(r.x0, r.y0, z0), Vec3(r.x1, r.y1, z1)});
  }

  Random rng_;
  const RandomBuildingConfig& cfg_;
  RandomBuilding* out_;
  Scene& scene_;

  int storeys_ = 1;
  double h_ = 3.0, t_ = 0.2, tw_ = 0.25, ti_ = 0.12, sensor_h_ = 1.2;
  double bx_ = 20, by_ = 12;
  double corridor_y0_ = 0, corridor_w_ = 2;
  double rooms_x0_ = 0, rooms_x1_ = 0;
  std::vector<double> storey_z_;
  std::vector<StairZone> zones_;
  std::vector<Rect> rooms_;         ///< the rooms of one storey's plan (the same on every storey)
  std::vector<Vec2> room_doors_;    ///< the middle of each room's door, on the corridor wall
  std::vector<double> door_w_;
  std::vector<Place> places_;
  // The entrance: a door in the south wall (0) or the west wall (1) of the ground floor.
  int entrance_side_ = 0;
  double entrance_along_ = 0.0;  ///< the door's middle, from the wall's start [m]
  double entrance_w_ = 1.2;
};

void Builder::wallWithDoors(const std::string& name, Vec2 a, Vec2 b, double z, double h, double t,
                            const std::vector<std::pair<double, double>>& doors) {
  // doors: (distance from a to the door's middle, width), sorted along the wall
  const double len = (b - a).norm();
  const Vec2 u = (b - a) / len;
  double from = 0.0;
  int piece = 0;
  auto add = [&](double s0, double s1) {
    if (s1 - s0 < 0.05) return;
    scene_.walls.push_back(WallSpec{name + "_" + std::to_string(piece++), a + s0 * u, a + s1 * u, z, h, t});
  };
  for (const auto& [mid, width] : doors) {
    add(from, mid - width / 2 - t / 2);
    from = mid + width / 2 + t / 2;
  }
  add(from, len);
}

Status Builder::build(std::uint64_t seed) {
  Scene& s = scene_;
  s.name = "random_" + std::to_string(seed);
  storeys_ = rng_.integer(cfg_.min_storeys, cfg_.max_storeys);
  h_ = rng_.uniform(cfg_.min_storey_height_m, cfg_.max_storey_height_m);
  t_ = rng_.uniform(cfg_.min_slab_m, cfg_.max_slab_m);
  tw_ = rng_.uniform(0.2, 0.3);
  ti_ = rng_.uniform(0.1, 0.15);
  sensor_h_ = rng_.uniform(0.5, 1.8);
  const double z0 = 0.0;
  for (int k = 0; k <= storeys_; ++k) storey_z_.push_back(z0 + k * h_);

  // Stair zones: one at the west end, in longer buildings a second at the east end.
  const int cores = storeys_ < 2 ? 0 : (rng_.chance(0.35) ? 2 : 1);
  double core_width = 0.0;
  for (int i = 0; i < cores; ++i) {
    StairZone z;
    z.core = randomCore(rng_, cfg_, h_, i == 0 ? "coreW" : "coreE");
    const double walkway = z.core.kind == StairCore::Kind::kLShaped ? 1.4 : 0.0;
    core_width = std::max(core_width, z.core.widthY() + walkway + 0.4);
    zones_.push_back(z);
    out_->features.push_back(std::string(StairCore::kindName(z.core.kind)) + " stair " +
                             std::to_string(static_cast<int>(std::lround(z.core.inclinationDeg()))) + " deg, " +
                             (z.core.walls ? "between walls" : "open") + ", " +
                             std::to_string(z.core.width_m).substr(0, 4) + " m wide");
  }
  corridor_w_ = rng_.uniform(1.5, 3.0);
  const bool two_sides = rng_.chance(0.6);
  const double room_depth = rng_.uniform(3.0, 6.0);
  by_ = std::max(corridor_w_ + room_depth * (two_sides ? 2 : 1), core_width) + 2 * tw_;
  corridor_y0_ = tw_ + (two_sides ? room_depth : 0.0);
  if (by_ - 2 * tw_ > corridor_w_ + room_depth * (two_sides ? 2 : 1)) {  // a wide core: widen the rooms
    corridor_y0_ = tw_ + (two_sides ? 0.5 * (by_ - 2 * tw_ - corridor_w_) : 0.0);
  }
  // Along x: [west zone][rooms][east zone].
  double x = tw_;
  for (std::size_t i = 0; i < zones_.size(); ++i) {
    StairZone& z = zones_[i];
    const double lobby = rng_.uniform(1.8, 3.0) + z.core.frontLandingDepth();
    const double len = z.core.lengthX() + 0.1 + lobby;
    if (i == 0) {
      z.zone = Rect{x, tw_, x + len, by_ - tw_};
      x += len;
    } else {
      z.zone = Rect{0, tw_, len, by_ - tw_};  // placed after the rooms, below
    }
  }
  rooms_x0_ = x;
  const int rooms_per_side = rng_.integer(1, 4);
  std::vector<double> room_w;
  for (int i = 0; i < rooms_per_side; ++i) room_w.push_back(rng_.uniform(3.0, 6.0));
  double rooms_len = 0.0;
  for (double w : room_w) rooms_len += w;
  rooms_x1_ = rooms_x0_ + rooms_len;
  x = rooms_x1_;
  if (zones_.size() == 2) {
    const double len = zones_[1].zone.x1;
    zones_[1].zone = Rect{x, tw_, x + len, by_ - tw_};
    x += len;
  }
  bx_ = x + tw_;
  // Each core against the zone's end wall, at a random place across.
  for (std::size_t i = 0; i < zones_.size(); ++i) {
    StairZone& z = zones_[i];
    const double W = z.core.widthY();
    const double walkway = z.core.kind == StairCore::Kind::kLShaped ? 1.4 : 0.0;
    const double y0 = z.zone.y0 + 0.1 + rng_.uniform(0.0, std::max(0.0, z.zone.y1 - z.zone.y0 - 0.2 - W - walkway));
    if (i == 0) {  // west: the shaft towards -x
      z.frame.origin = Vec2(z.zone.x0 + 0.1 + z.core.lengthX(), y0);
      z.frame.ex = Vec2(-1, 0);
    } else {
      z.frame.origin = Vec2(z.zone.x1 - 0.1 - z.core.lengthX(), y0);
      z.frame.ex = Vec2(1, 0);
    }
    z.frame.ey = Vec2(0, 1);
    const double lobby_x = z.frame.origin.x() - z.frame.ex.x() * (z.core.frontLandingDepth() + 0.5 * (z.zone.x1 - z.zone.x0 - 0.1 - z.core.lengthX() - z.core.frontLandingDepth()));
    z.lobby_centre = Vec2(lobby_x, 0.5 * (z.zone.y0 + z.zone.y1));
  }
  // Rooms on the corridor's sides.
  double rx = rooms_x0_;
  for (double w : room_w) {
    const double door = rng_.uniform(cfg_.min_door_m, cfg_.max_door_m);
    if (two_sides) {
      rooms_.push_back(Rect{rx, tw_, rx + w, corridor_y0_});
      room_doors_.emplace_back(rx + rng_.uniform(0.3 + door / 2, std::max(0.31 + door / 2, w - 0.3 - door / 2)), corridor_y0_);
      door_w_.push_back(door);
    }
    const double door_n = rng_.uniform(cfg_.min_door_m, cfg_.max_door_m);
    rooms_.push_back(Rect{rx, corridor_y0_ + corridor_w_, rx + w, by_ - tw_});
    room_doors_.emplace_back(rx + rng_.uniform(0.3 + door_n / 2, std::max(0.31 + door_n / 2, w - 0.3 - door_n / 2)),
                             corridor_y0_ + corridor_w_);
    door_w_.push_back(door_n);
    rx += w;
  }

  // Slabs: a floor per storey (openings over the flights below), and the roof.
  std::vector<std::vector<Vec2List>> holes(static_cast<std::size_t>(storeys_ + 1));
  const std::vector<double> floors(storey_z_.begin(), storey_z_.end() - 1);  // not the roof: no flight leads onto it
  for (StairZone& z : zones_) addCore(z.core, z.frame, floors, sensor_h_, &s, &holes, &out_->sample.sensor_path);
  for (int k = 0; k <= storeys_; ++k) {
    SlabSpec slab;
    slab.name = k < storeys_ ? "floor" + std::to_string(k) : "roof";
    slab.polygon = Rect{0, 0, bx_, by_}.polygon();
    slab.holes = holes[static_cast<std::size_t>(k)];
    slab.z_m = storey_z_[static_cast<std::size_t>(k)];
    slab.thickness_m = t_;
    slab.storey = k < storeys_ ? k : -1;
    s.slabs.push_back(slab);
    if (k < storeys_) s.storeys.push_back(StoreySpec{"storey" + std::to_string(k), slab.z_m});
  }
  chooseEntrance();
  for (int k = 0; k < storeys_; ++k) storeyInterior(k, storey_z_[static_cast<std::size_t>(k)]);
  yard();
  queries();

  std::ostringstream d;
  d << storeys_ << " storeys " << std::fixed;
  d.precision(2);
  d << h_ << " m apart, slabs " << t_ << " m, " << bx_ << " x " << by_ << " m";
  s.description = d.str();
  out_->features.insert(out_->features.begin(), s.description);

  // The scan: density, noise, outliers, the cloud's tilt and offset, the file format.
  SampleConfig& sc = out_->sample;
  sc.seed = seed;
  const double requested = rng_.logUniform(cfg_.min_density, cfg_.max_density);
  const double area = sceneSurfaceArea(s);
  sc.density_per_m2 = std::min(requested, static_cast<double>(cfg_.max_points) / std::max(1.0, area));
  sc.noise_m = rng_.uniform(0.0, cfg_.max_noise_m);
  sc.outlier_fraction = rng_.uniform(0.0, cfg_.max_outlier_fraction);
  sc.sensor_range_m = 25.0;
  s.density_per_m2 = sc.density_per_m2;
  s.noise_m = sc.noise_m;
  const double tilt = rng_.uniform(0.0, cfg_.max_tilt_deg) * M_PI / 180.0;
  const double axis = rng_.uniform(0.0, 2.0 * M_PI);
  const double yaw = rng_.uniform(-M_PI, M_PI);
  const Vec3 offset(rng_.uniform(-1, 1) * cfg_.max_offset_m, rng_.uniform(-1, 1) * cfg_.max_offset_m,
                    rng_.uniform(-0.05, 0.05) * cfg_.max_offset_m);
  Isometry3 T = Isometry3::Identity();
  T.linear() = (Eigen::AngleAxisd(tilt, Vec3(std::cos(axis), std::sin(axis), 0.0)) * Eigen::AngleAxisd(yaw, Vec3::UnitZ()))
                   .toRotationMatrix();
  T.translation() = offset;
  sc.cloud_from_scene = T;
  const double f = rng_.uniform();
  out_->format = f < 0.4 ? "pcd" : f < 0.7 ? "ply" : "xyz";
  std::ostringstream scan;
  scan.precision(3);
  scan << "scan: " << sc.density_per_m2 << " points/m^2 (drawn " << requested << "), noise " << sc.noise_m * 100
       << " cm, outliers " << sc.outlier_fraction * 100 << " %, tilted " << tilt * 180 / M_PI << " deg, "
       << out_->format;
  out_->features.push_back(scan.str());
  return Status::Ok();
}

void Builder::storeyInterior(int k, double z) {
  const double wall_h = h_ - t_;  // up to the slab above
  const std::string p = "s" + std::to_string(k);
  // Exterior walls; the ground floor's south wall has the entrance door.
  std::vector<std::pair<double, double>> entrance;
  if (k == 0) entrance.push_back({entrance_along_, entrance_w_});
  const std::vector<std::pair<double, double>> none;
  wallWithDoors(p + "_ext_s", Vec2(tw_ / 2, tw_ / 2), Vec2(bx_ - tw_ / 2, tw_ / 2), z, wall_h, tw_,
                entrance_side_ == 0 ? entrance : none);
  wallWithDoors(p + "_ext_n", Vec2(tw_ / 2, by_ - tw_ / 2), Vec2(bx_ - tw_ / 2, by_ - tw_ / 2), z, wall_h, tw_, none);
  wallWithDoors(p + "_ext_w", Vec2(tw_ / 2, tw_ / 2), Vec2(tw_ / 2, by_ - tw_ / 2), z, wall_h, tw_,
                entrance_side_ == 1 ? entrance : none);
  wallWithDoors(p + "_ext_e", Vec2(bx_ - tw_ / 2, tw_ / 2), Vec2(bx_ - tw_ / 2, by_ - tw_ / 2), z, wall_h, tw_, {});
  // Corridor walls with the rooms' doors, and the walls between rooms.
  std::vector<std::pair<double, double>> south, north;
  for (std::size_t i = 0; i < rooms_.size(); ++i) {
    auto& side = room_doors_[i].y() <= corridor_y0_ + 1e-9 ? south : north;
    side.push_back({room_doors_[i].x() - rooms_x0_, door_w_[i]});
  }
  std::sort(south.begin(), south.end());
  std::sort(north.begin(), north.end());
  if (corridor_y0_ > tw_ + 1e-9) {
    wallWithDoors(p + "_corr_s", Vec2(rooms_x0_, corridor_y0_), Vec2(rooms_x1_, corridor_y0_), z, wall_h, ti_, south);
  }
  wallWithDoors(p + "_corr_n", Vec2(rooms_x0_, corridor_y0_ + corridor_w_), Vec2(rooms_x1_, corridor_y0_ + corridor_w_), z,
                wall_h, ti_, north);
  for (std::size_t i = 0; i < rooms_.size(); ++i) {
    const Rect& r = rooms_[i];
    for (double xw : {r.x0, r.x1}) {
      if (xw <= tw_ + 1e-9 || xw >= bx_ - tw_ - 1e-9) continue;
      scene_.walls.push_back(WallSpec{p + "_room" + std::to_string(i) + "_" + (xw == r.x0 ? "w" : "e"), Vec2(xw, r.y0),
                                      Vec2(xw, r.y1), z, wall_h, ti_});
    }
  }
  // The corridor ends in a wall where no stair zone continues it.
  if (zones_.empty() || zones_.size() < 2) {
    scene_.walls.push_back(WallSpec{p + "_corr_end", Vec2(rooms_x1_, corridor_y0_), Vec2(rooms_x1_, corridor_y0_ + corridor_w_),
                                    z, wall_h, ti_});
  }
  // Scan positions: along the corridor, through each door into its room, each lobby.
  const double cy = corridor_y0_ + corridor_w_ / 2;
  for (double x = rooms_x0_ + 0.5; x <= rooms_x1_ - 0.5; x += 1.5) sensor(x, cy, z);
  std::vector<Rect> taken;
  for (std::size_t i = 0; i < rooms_.size(); ++i) {
    const Vec2 d = room_doors_[i];
    const double into = rooms_[i].centre().y() > d.y() ? 0.6 : -0.6;
    sensor(d.x(), d.y() + into, z);
    sensor(rooms_[i].centre().x(), rooms_[i].centre().y(), z);
    furnishRoom(k, z, rooms_[i], d, &taken);
  }
  for (const StairZone& zn : zones_) {
    sensor(zn.lobby_centre.x(), zn.lobby_centre.y(), z);
    sensor(zn.lobby_centre.x(), 0.5 * (zn.lobby_centre.y() + zn.zone.y0), z);
    sensor(zn.lobby_centre.x(), 0.5 * (zn.lobby_centre.y() + zn.zone.y1), z);
  }
  // Places for queries: the corridor's middle, the lobbies, the rooms' middles.
  places_.push_back(Place{p + "_corridor", Vec3(0.5 * (rooms_x0_ + rooms_x1_), cy, z), k});
  for (std::size_t i = 0; i < zones_.size(); ++i) {
    places_.push_back(Place{p + "_lobby" + std::to_string(i), Vec3(zones_[i].lobby_centre.x(), zones_[i].lobby_centre.y(), z), k});
  }
  for (std::size_t i = 0; i < rooms_.size(); ++i) {
    places_.push_back(Place{p + "_room" + std::to_string(i), Vec3(rooms_[i].centre().x(), rooms_[i].centre().y(), z), k});
  }
}

void Builder::furnishRoom(int k, double z, const Rect& room, const Vec2& door, std::vector<Rect>* taken) {
  const std::string p = "s" + std::to_string(k) + "_furniture" + std::to_string(scene_.boxes.size());
  // Kept clear: the door's swing and the room's middle (scans and queries stand there).
  const Rect door_zone{door.x() - 1.0, door.y() - 1.2, door.x() + 1.0, door.y() + 1.2};
  const Vec2 c = room.centre();
  const Rect middle{c.x() - 0.9, c.y() - 0.9, c.x() + 0.9, c.y() + 0.9};
  const int items = rng_.integer(0, 4);
  for (int i = 0; i < items; ++i) {
    const double kind = rng_.uniform();
    double sx, sy, height;
    if (kind < 0.4) sx = rng_.uniform(0.8, 1.6), sy = rng_.uniform(0.6, 0.9), height = rng_.uniform(0.7, 0.78);  // table
    else if (kind < 0.7) sx = rng_.uniform(0.8, 2.0), sy = rng_.uniform(0.4, 0.6), height = rng_.uniform(1.6, 2.2);  // cabinet
    else sx = rng_.uniform(0.4, 0.5), sy = rng_.uniform(0.4, 0.5), height = rng_.uniform(0.4, 0.9);  // chair, box
    if (rng_.chance(0.5)) std::swap(sx, sy);
    for (int attempt = 0; attempt < 10; ++attempt) {
      const double x0 = rng_.uniform(room.x0 + ti_, room.x1 - ti_ - sx), y0 = rng_.uniform(room.y0 + ti_, room.y1 - ti_ - sy);
      const Rect r{x0, y0, x0 + sx, y0 + sy};
      if (r.x0 < room.x0 + ti_ || r.y0 < room.y0 + ti_ || r.overlaps(door_zone, 0.0) || r.overlaps(middle, 0.0)) continue;
      if (std::any_of(taken->begin(), taken->end(), [&](const Rect& o) { return r.overlaps(o, 0.3); })) continue;
      taken->push_back(r);
      box(p + "_" + std::to_string(i), r, z, z + height);
      break;
    }
  }
  // Clutter: small things on the floor.
  const int clutter = rng_.integer(0, 3);
  for (int i = 0; i < clutter; ++i) {
    const double sz = rng_.uniform(0.1, 0.35);
    const double x0 = rng_.uniform(room.x0 + ti_, room.x1 - ti_ - sz), y0 = rng_.uniform(room.y0 + ti_, room.y1 - ti_ - sz);
    const Rect r{x0, y0, x0 + sz, y0 + sz};
    if (r.overlaps(door_zone, 0.0) || r.overlaps(middle, 0.0)) continue;
    if (std::any_of(taken->begin(), taken->end(), [&](const Rect& o) { return r.overlaps(o, 0.05); })) continue;
    taken->push_back(r);
    box(p + "_clutter" + std::to_string(i), r, z, z + rng_.uniform(0.1, 0.4));
  }
}

void Builder::chooseEntrance() {
  if (!zones_.empty()) {  // the south wall, in the first stair zone's lobby
    const StairZone& z = zones_[0];
    const double lobby_x0 = z.frame.origin.x() + z.core.frontLandingDepth(), lobby_x1 = z.zone.x1;
    entrance_w_ = rng_.uniform(1.0, std::max(1.0, std::min(2.0, lobby_x1 - lobby_x0 - 0.6)));
    const double lo = lobby_x0 + entrance_w_ / 2 + 0.3, hi = std::max(lo, lobby_x1 - entrance_w_ / 2 - 0.3);
    entrance_side_ = 0;
    entrance_along_ = rng_.uniform(lo, hi) - tw_ / 2;
  } else {  // the west wall, at the corridor's end
    entrance_side_ = 1;
    entrance_w_ = rng_.uniform(1.0, std::max(1.0, corridor_w_ - 0.3));
    entrance_along_ = corridor_y0_ + corridor_w_ / 2 - tw_ / 2;
  }
}

void Builder::yard() {
  // The door's middle on the building's edge, the way out (n) and along the wall (a).
  const Vec2 door = entrance_side_ == 0 ? Vec2(entrance_along_ + tw_ / 2, 0.0) : Vec2(0.0, entrance_along_ + tw_ / 2);
  const Vec2 n = entrance_side_ == 0 ? Vec2(0, -1) : Vec2(-1, 0);
  const Vec2 a(-n.y(), n.x());
  const double z0 = storey_z_[0];
  // The entrance: a ramp, or a short stair where the step up is high enough for one.
  const bool stair = rng_.chance(0.35);
  double run, drop;
  const double width = entrance_w_ - 0.2;
  if (stair) {
    drop = rng_.uniform(0.45, 1.2);
    const int steps = std::max(3, static_cast<int>(std::lround(drop / 0.16)));
    const double tread = rng_.uniform(0.28, 0.35);
    run = (steps - 1) * tread;
    StairSpec st;
    st.name = "entrance_stair";
    const Vec2 start = door + n * run;
    st.start = Vec3(start.x(), start.y(), z0 - drop);
    st.yaw_deg = std::atan2(-n.y(), -n.x()) * 180.0 / M_PI;
    st.steps = steps;
    st.rise_m = drop / steps;
    st.run_m = tread;
    st.width_m = width;
    st.handrails = rng_.chance(0.5);
    scene_.stairs.push_back(st);
    out_->features.push_back("entrance stair of " + std::to_string(steps) + " steps");
  } else {
    const double angle = rng_.uniform(cfg_.min_ramp_deg, cfg_.max_ramp_deg) * M_PI / 180.0;
    run = rng_.uniform(2.5, 8.0);
    drop = run * std::tan(angle);
    RampSpec r;
    r.name = "entrance_ramp";
    const Vec2 start = door + n * run;
    r.start = Vec3(start.x(), start.y(), z0 - drop);
    r.yaw_deg = std::atan2(-n.y(), -n.x()) * 180.0 / M_PI;
    r.run_m = run;
    r.rise_m = drop;
    r.width_m = width;
    scene_.ramps.push_back(r);
    out_->features.push_back("entrance ramp " + std::to_string(static_cast<int>(std::lround(angle * 180 / M_PI))) + " deg");
  }
  const double zy = z0 - drop;
  // A platform beside the entrance, up its own ramp.
  double out_to = run + 4.0, side_lo = -(entrance_w_ / 2 + 4.0), side_hi = entrance_w_ / 2 + 4.0;
  if (rng_.chance(0.5)) {
    const double angle = rng_.uniform(cfg_.min_ramp_deg, cfg_.max_ramp_deg) * M_PI / 180.0;
    const double pw = rng_.uniform(2.5, 5.0), pd = rng_.uniform(2.0, 4.0);
    const double rise = std::min(rng_.uniform(0.5, 1.4), 8.0 * std::tan(angle));
    const double prun = rise / std::tan(angle);
    const double c = (rng_.chance(0.5) ? 1 : -1) * (entrance_w_ / 2 + pw / 2 + rng_.uniform(1.0, 2.5));
    const double s0 = rng_.uniform(1.5, 3.0) + prun;
    SlabSpec plat;
    plat.name = "platform";
    const Vec2 p0 = door + n * s0 + a * (c - pw / 2), p1 = door + n * (s0 + pd) + a * (c + pw / 2);
    plat.polygon = Rect{std::min(p0.x(), p1.x()), std::min(p0.y(), p1.y()), std::max(p0.x(), p1.x()), std::max(p0.y(), p1.y())}.polygon();
    plat.z_m = zy + rise;
    plat.thickness_m = rise;
    scene_.slabs.push_back(plat);
    RampSpec r;
    r.name = "platform_ramp";
    const Vec2 foot = door + n * (s0 - prun) + a * c;
    r.start = Vec3(foot.x(), foot.y(), zy);
    r.yaw_deg = std::atan2(n.y(), n.x()) * 180.0 / M_PI;
    r.run_m = prun;
    r.rise_m = rise;
    r.width_m = std::min(pw - 0.4, rng_.uniform(1.2, 2.5));
    scene_.ramps.push_back(r);
    const Vec2 pc = door + n * (s0 + pd / 2) + a * c;
    places_.push_back(Place{"platform", Vec3(pc.x(), pc.y(), plat.z_m), -1});
    for (double d = 0.0; d <= prun; d += 1.0) {
      const Vec2 q = door + n * (s0 - prun + d) + a * c;
      sensor(q.x(), q.y(), zy + rise * d / prun);
    }
    sensor(pc.x(), pc.y(), plat.z_m);
    out_to = std::max(out_to, s0 + pd + 2.0);
    side_lo = std::min(side_lo, c - pw / 2 - 2.0);
    side_hi = std::max(side_hi, c + pw / 2 + 2.0);
    out_->features.push_back("platform " + std::to_string(rise).substr(0, 4) + " m up a " +
                             std::to_string(static_cast<int>(std::lround(angle * 180 / M_PI))) + " deg ramp");
  }
  SlabSpec y;
  y.name = "yard";
  const Vec2 c0 = door + a * side_lo, c1 = door + n * out_to + a * side_hi;
  y.polygon = Rect{std::min(c0.x(), c1.x()), std::min(c0.y(), c1.y()), std::max(c0.x(), c1.x()), std::max(c0.y(), c1.y())}.polygon();
  y.z_m = zy;
  y.thickness_m = 0.3;
  scene_.slabs.push_back(y);
  const Vec2 yc = door + n * (run + 1.5);
  places_.insert(places_.begin(), Place{"yard", Vec3(yc.x(), yc.y(), zy), -1});
  for (double s = side_lo + 1.0; s <= side_hi - 1.0; s += 2.0) {
    const Vec2 q = door + n * (run + 1.5) + a * s;
    sensor(q.x(), q.y(), zy);
  }
  for (double d = 0.0; d <= run; d += 1.0) {
    const Vec2 q = door + n * (run - d);
    sensor(q.x(), q.y(), zy + drop * d / run);
  }
  sensor(door.x() - n.x() * 0.8, door.y() - n.y() * 0.8, z0);  // just inside the door
}

void Builder::queries() {
  // Places grouped by where they are: the yard, each storey, the platform.
  std::vector<std::vector<const Place*>> groups;
  std::vector<std::string> group_names;
  for (const Place& p : places_) {
    const std::string g = p.storey >= 0 ? "s" + std::to_string(p.storey) : p.name;
    const auto it = std::find(group_names.begin(), group_names.end(), g);
    if (it == group_names.end()) {
      group_names.push_back(g);
      groups.push_back({&p});
    } else {
      groups[static_cast<std::size_t>(it - group_names.begin())].push_back(&p);
    }
  }
  auto pick = [&](const std::vector<const Place*>& g) {
    // Half the time the first place of the group (a storey's corridor), else any.
    return rng_.chance(0.5) ? g.front() : g[static_cast<std::size_t>(rng_.integer(0, static_cast<int>(g.size()) - 1))];
  };
  auto add = [&](const std::string& name, const Place& a, const Place& b) {
    QuerySpec q;
    q.name = name;
    q.start << a.position, rng_.uniform(-M_PI, M_PI);
    q.goal << b.position, rng_.uniform(-M_PI, M_PI);
    q.start_storey = a.storey;
    q.goal_storey = b.storey;
    scene_.queries.push_back(q);
  };
  for (std::size_t i = 0; i < groups.size(); ++i) {
    for (std::size_t j = i + 1; j < groups.size(); ++j) {
      add(group_names[i] + "_to_" + group_names[j], *pick(groups[i]), *pick(groups[j]));
    }
  }
  // On each storey, from the corridor into one of its rooms (through its door).
  for (std::size_t i = 0; i < groups.size(); ++i) {
    if (groups[i].size() < 2 || groups[i].front()->storey < 0) continue;
    const Place* room = groups[i][static_cast<std::size_t>(rng_.integer(1, static_cast<int>(groups[i].size()) - 1))];
    add(group_names[i] + "_" + groups[i].front()->name.substr(group_names[i].size() + 1) + "_to_" +
            room->name.substr(group_names[i].size() + 1),
        *groups[i].front(), *room);
  }
}

}  // namespace

double sceneSurfaceArea(const Scene& scene) {
  double a = 0.0;
  for (const SlabSpec& s : scene.slabs) {
    a += 2.0 * slabArea(s);
    auto perimeter = [](const Vec2List& r) {
      double p = 0.0;
      for (std::size_t i = 0; i < r.size(); ++i) p += (r[(i + 1) % r.size()] - r[i]).norm();
      return p;
    };
    a += perimeter(s.polygon) * s.thickness_m;
    for (const Vec2List& h : s.holes) a += perimeter(h) * s.thickness_m;
  }
  for (const RampSpec& r : scene.ramps) a += r.width_m * (2.0 * std::hypot(r.run_m, r.rise_m) + r.rise_m) + r.run_m * r.rise_m;
  for (const StairSpec& s : scene.stairs) {
    const double len = stairLength(s), height = s.steps * s.rise_m;
    a += s.width_m * ((s.steps - 1) * s.run_m + height + std::hypot(len, height)) + 2.0 * len * height;
    for (const OrientedBox& b : handrailBoxes(s)) a += 8.0 * (b.half.x() * b.half.y() + b.half.y() * b.half.z() + b.half.x() * b.half.z());
  }
  for (const WallSpec& w : scene.walls) {
    const OrientedBox b = wallBox(w);
    a += 8.0 * (b.half.x() * b.half.y() + b.half.y() * b.half.z() + b.half.x() * b.half.z());
  }
  for (const BoxSpec& bs : scene.boxes) {
    const Vec3 e = bs.max - bs.min;
    a += 2.0 * (e.x() * e.y() + e.y() * e.z() + e.x() * e.z());
  }
  return a;
}

Status generateRandomBuilding(std::uint64_t seed, const RandomBuildingConfig& config, RandomBuilding* out) {
  if (config.min_storeys < 1 || config.max_storeys < config.min_storeys) {
    return Status(StatusCode::kInvalidArgument, "random building: storeys must be 1 <= min <= max");
  }
  *out = RandomBuilding{};
  Builder b(seed, config, out);
  Status s = b.build(seed);
  if (!s.ok()) return s;
  GroundTruth check;
  s = computeGroundTruth(out->scene, &check);
  if (!s.ok()) return Status(StatusCode::kInternal, "random building " + std::to_string(seed) + " is inconsistent: " + s.message());
  return Status::Ok();
}

}  // namespace planemap::scenes
