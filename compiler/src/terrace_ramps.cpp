// Stage 3a (before the stair merge): ramps of height-quantised clouds. A voxel map stores a
// ramp as terraces one voxel high: level patches whose heights step by exactly the quantum.
// A one-voxel step is below the map's resolution, so a chain of such terraces is read as the
// sloped surface it samples and cut into planar pieces (a curved ramp becomes a chain of
// connected planes). Clouds whose heights are not quantised pass through untouched.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <unordered_map>

#include "planemap/compiler/stages.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler {
namespace {

using detail::kDeg;
constexpr double kMaxDepthRatio = 3.0;  ///< the deepest terrace of a ramp piece at most this times the shallowest

/// The step of the cloud's height lattice, or 0 when its heights are not quantised.
double heightQuantum(const AnalysedCloud& cloud, const TerraceConfig& config, double* z0) {
  if (cloud.points.empty() || config.max_quantum_m <= 0.0) return 0.0;
  std::vector<std::int64_t> mm;
  mm.reserve(cloud.points.size());
  for (const Point3f& p : cloud.points) mm.push_back(std::llround(1000.0 * static_cast<double>(p.z())));
  std::sort(mm.begin(), mm.end());
  mm.erase(std::unique(mm.begin(), mm.end()), mm.end());
  // A quantised cloud has few distinct heights; a scan has one per millimetre it spans.
  if (mm.size() < 3 || mm.size() > 20000) return 0.0;
  std::vector<std::int64_t> steps;
  for (std::size_t i = 1; i < mm.size(); ++i) steps.push_back(mm[i] - mm[i - 1]);
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  const double q = 1e-3 * static_cast<double>(steps[steps.size() / 2]);
  if (q < config.min_quantum_m || q > config.max_quantum_m) return 0.0;
  *z0 = 1e-3 * static_cast<double>(mm.front());
  std::size_t on = 0;
  for (const Point3f& p : cloud.points) {
    const double r = (static_cast<double>(p.z()) - *z0) / q;
    on += std::abs(r - std::round(r)) <= 0.05 ? 1 : 0;
  }
  return static_cast<double>(on) >= config.min_quantised_fraction * static_cast<double>(cloud.points.size()) ? q : 0.0;
}

/// A terrace: the level points of one lattice height, connected across neighbouring cells.
struct Terrace {
  std::vector<int> indices;
  int level = 0;
  int piece = -1;  // the ramp piece it became part of
};

/// The plane a run of terraces samples: level across its ascent, rising along it through the
/// terraces' centres (a voxel map's terrace is centred on the ramp; a least-squares fit of the
/// staircase itself is shallow by the factor 1 - 1/n^2 for n terraces, which leaves
/// neighbouring pieces half a step apart at their seam), and how well it fits.
struct RampFit {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // weighted mean of the terraces' centres
  Eigen::Vector2d run = Eigen::Vector2d::UnitX();    // horizontal ascent direction
  double z0 = 0.0, slope = 0.0;
  double worst_centre_m = 0.0;  // largest |mean residual| of one terrace
  double worst_point_m = 0.0;   // largest |residual| of one point
  double height(const Point3f& p) const { return z0 + slope * run.dot(p.head<2>().cast<double>() - origin); }
  double inclinationRad() const { return std::atan(std::abs(slope)); }
  Vec3 normal() const { return Vec3(-slope * run.x(), -slope * run.y(), 1.0).normalized(); }
};

/// The points of consecutive terraces a piece is fitted through (all of each, or a helix's
/// inliers).
using TerracePoints = std::vector<const std::vector<int>*>;

RampFit fitRamp(const AnalysedCloud& cloud, const TerracePoints& points) {
  RampFit f;
  struct Centre {
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
    double z = 0.0, w = 0.0;
  };
  std::vector<Centre> centres;
  double wsum = 0.0;
  for (const std::vector<int>* terrace : points) {
    Centre c;
    for (int i : *terrace) {
      c.xy += cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>();
      c.z += static_cast<double>(cloud.points[static_cast<std::size_t>(i)].z());
    }
    c.w = static_cast<double>(terrace->size());
    c.xy /= c.w;
    c.z /= c.w;
    f.origin += c.w * c.xy;
    f.z0 += c.w * c.z;
    wsum += c.w;
    centres.push_back(c);
  }
  f.origin /= wsum;
  f.z0 /= wsum;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Centre& c : centres) cov += c.w * (c.xy - f.origin) * (c.xy - f.origin).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  f.run = eig.eigenvectors().col(1);
  double suu = 0.0, suz = 0.0;
  for (const Centre& c : centres) {
    const double u = f.run.dot(c.xy - f.origin);
    suu += c.w * u * u;
    suz += c.w * u * (c.z - f.z0);
  }
  f.slope = suu > 1e-9 ? suz / suu : 0.0;
  if (f.slope < 0.0) f.run = -f.run, f.slope = -f.slope;
  for (const std::vector<int>* terrace : points) {
    double sum = 0.0;
    for (int i : *terrace) {
      const Point3f& p = cloud.points[static_cast<std::size_t>(i)];
      const double r = static_cast<double>(p.z()) - f.height(p);
      sum += r;
      f.worst_point_m = std::max(f.worst_point_m, std::abs(r));
    }
    f.worst_centre_m = std::max(f.worst_centre_m, std::abs(sum / static_cast<double>(terrace->size())));
  }
  return f;
}

/// The cells of the lattice that hold terrace points, and the terrace of each.
struct TerraceGrid {
  std::vector<std::int64_t> keys;                  // sorted cell keys (x, y, level)
  std::unordered_map<std::int64_t, int> slot;      // key -> index into keys
  std::vector<int> terrace;                        // per cell: its terrace
};

/// Stage step 1. Terraces: points with near-vertical normals (not in a wall), one lattice
/// height, connected across the 8 neighbouring cells.
std::vector<Terrace> buildTerraces(const AnalysedCloud& cloud, const ClassifiedPlanes& planes, const TerraceConfig& config,
                                   double q, double z0, double g, TerraceGrid* grid) {
  std::vector<char> vertical(cloud.points.size(), 0);
  for (const PlaneCandidate& p : planes.vertical) {
    for (int i : p.indices) vertical[static_cast<std::size_t>(i)] = 1;
  }
  const double min_nz = std::cos(config.normal_deg * kDeg);
  std::unordered_map<std::int64_t, std::vector<int>> cells;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (vertical[i] || std::abs(cloud.normals[i].z()) < min_nz) continue;
    const Point3f& p = cloud.points[i];
    cells[detail::cellKey(static_cast<int>(std::lround(p.x() / g)), static_cast<int>(std::lround(p.y() / g)),
                          static_cast<int>(std::lround((static_cast<double>(p.z()) - z0) / q)))]
        .push_back(static_cast<int>(i));
  }
  std::vector<std::int64_t>& keys = grid->keys;
  keys.reserve(cells.size());
  for (const auto& kv : cells) keys.push_back(kv.first);
  std::sort(keys.begin(), keys.end());  // deterministic labels
  for (std::size_t k = 0; k < keys.size(); ++k) grid->slot[keys[k]] = static_cast<int>(k);
  detail::DisjointSets sets(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    int x, y, z;
    detail::cellCoords(keys[k], &x, &y, &z);
    for (int d = 0; d < 9; ++d) {
      const auto it = grid->slot.find(detail::cellKey(x + d % 3 - 1, y + d / 3 - 1, z));
      if (it != grid->slot.end()) sets.unite(static_cast<int>(k), it->second);
    }
  }
  std::map<int, int> root_terrace;
  std::vector<Terrace> terraces;
  grid->terrace.assign(keys.size(), -1);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const int root = sets.find(static_cast<int>(k));
    auto it = root_terrace.find(root);
    if (it == root_terrace.end()) {
      it = root_terrace.emplace(root, static_cast<int>(terraces.size())).first;
      terraces.emplace_back();
      int x, y, z;
      detail::cellCoords(keys[k], &x, &y, &z);
      terraces.back().level = z;
    }
    grid->terrace[k] = it->second;
    const std::vector<int>& idx = cells[keys[k]];
    std::vector<int>& dst = terraces[static_cast<std::size_t>(it->second)].indices;
    dst.insert(dst.end(), idx.begin(), idx.end());
  }
  return terraces;
}

/// Stage step 2. Steps: cells of a terrace next to cells of a terrace one level up; a step's
/// length is how many cells of the lower terrace touch the upper one. (lower, upper) -> cells.
std::map<std::pair<int, int>, int> stepLengths(const TerraceGrid& grid) {
  std::map<std::pair<int, int>, int> contact;
  for (std::size_t k = 0; k < grid.keys.size(); ++k) {
    int x, y, z;
    detail::cellCoords(grid.keys[k], &x, &y, &z);
    int ups[8], n_up = 0;  // each lower cell counts once per upper terrace it touches
    for (int d = 0; d < 9; ++d) {
      if (d == 4) continue;
      const auto it = grid.slot.find(detail::cellKey(x + d % 3 - 1, y + d / 3 - 1, z + 1));
      if (it == grid.slot.end()) continue;
      const int up = grid.terrace[static_cast<std::size_t>(it->second)];
      if (std::find(ups, ups + n_up, up) != ups + n_up) continue;
      ups[n_up++] = up;
      ++contact[{grid.terrace[k], up}];
    }
  }
  return contact;
}

/// Stage step 3. Chains, from their foot up: a terrace and the one above it are consecutive
/// when each is the other's longest step. Only treads chain: a terrace deeper than
/// max_tread_depth_m is a floor or a landing, one shallower than min_cells a stair's tread
/// (left to the stair stage).
std::vector<std::vector<int>> chainTerraces(const std::vector<Terrace>& terraces, const std::vector<double>& depth,
                                            const std::map<std::pair<int, int>, int>& contact, int min_contact,
                                            const TerraceConfig& config, double min_cells, double g) {
  std::vector<char> tread(terraces.size(), 0);
  for (std::size_t t = 0; t < terraces.size(); ++t) {
    tread[t] = terraces[t].indices.size() >= 3 && depth[t] >= (min_cells - 1.0) * g &&
               depth[t] <= config.max_tread_depth_m;
  }
  std::vector<int> best_up(terraces.size(), -1), best_down(terraces.size(), -1);
  std::vector<int> up_len(terraces.size(), 0), down_len(terraces.size(), 0);
  // Equal steps: the larger terrace (a sliver a missing row of points cut off a terrace
  // touches the next one as long as the terrace does).
  auto better = [&](int cand, int cand_len, int cur, int cur_len) {
    if (cand_len != cur_len) return cand_len > cur_len;
    return terraces[static_cast<std::size_t>(cand)].indices.size() > terraces[static_cast<std::size_t>(cur)].indices.size();
  };
  for (const auto& [pair, cells_touching] : contact) {
    const auto [lo, hi] = pair;
    if (cells_touching < min_contact || !tread[static_cast<std::size_t>(lo)] || !tread[static_cast<std::size_t>(hi)]) continue;
    const std::size_t l = static_cast<std::size_t>(lo), h = static_cast<std::size_t>(hi);
    if (best_up[l] < 0 || better(hi, cells_touching, best_up[l], up_len[l])) up_len[l] = cells_touching, best_up[l] = hi;
    if (best_down[h] < 0 || better(lo, cells_touching, best_down[h], down_len[h])) down_len[h] = cells_touching, best_down[h] = lo;
  }
  auto linkedUp = [&](int t) {
    const int u = best_up[static_cast<std::size_t>(t)];
    return u >= 0 && best_down[static_cast<std::size_t>(u)] == t ? u : -1;
  };
  std::vector<char> has_below(terraces.size(), 0);
  for (std::size_t t = 0; t < terraces.size(); ++t) {
    const int u = linkedUp(static_cast<int>(t));
    if (u >= 0) has_below[static_cast<std::size_t>(u)] = 1;
  }
  std::vector<std::vector<int>> chains;
  for (std::size_t t0 = 0; t0 < terraces.size(); ++t0) {
    if (has_below[t0] || linkedUp(static_cast<int>(t0)) < 0) continue;
    std::vector<int> chain{static_cast<int>(t0)};
    for (int u = linkedUp(static_cast<int>(t0)); u >= 0; u = linkedUp(u)) chain.push_back(u);  // levels rise: no cycle
    chains.push_back(std::move(chain));
  }
  return chains;
}

/// A ramp piece: its terraces (in chain order), its points and its fitted plane.
struct Piece {
  std::vector<int> terraces;
  PlaneCandidate plane;
  RampFit fit;
};

/// How far a chain turns [deg]: the summed change of heading along its terraces' centres,
/// taken every few terraces (one terrace's centre wanders with its outline). A straight flight
/// turns by its noise; a helix by a full turn per storey.
double chainTurnDeg(const AnalysedCloud& cloud, const std::vector<Terrace>& terraces, const std::vector<int>& chain) {
  constexpr std::size_t kStride = 3;
  std::vector<Eigen::Vector2d> centres;
  for (std::size_t k = 0; k < chain.size(); k += kStride) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    const std::vector<int>& idx = terraces[static_cast<std::size_t>(chain[k])].indices;
    for (int i : idx) c += cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>();
    centres.push_back(c / static_cast<double>(idx.size()));
  }
  double turn = 0.0;
  for (std::size_t k = 2; k < centres.size(); ++k) {
    const Eigen::Vector2d a = centres[k - 1] - centres[k - 2], b = centres[k] - centres[k - 1];
    if (a.norm() < 1e-9 || b.norm() < 1e-9) continue;
    turn += std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
  }
  return turn / kDeg;
}

/// The points of terraces first..last of a chain within `tolerance` of `fit`, terrace by terrace.
std::vector<std::vector<int>> pointsNear(const AnalysedCloud& cloud, const std::vector<Terrace>& terraces,
                                         const std::vector<int>& chain, std::size_t first, std::size_t last,
                                         const RampFit& fit, double tolerance) {
  std::vector<std::vector<int>> near;
  for (std::size_t k = first; k <= last; ++k) {
    near.emplace_back();
    for (int i : terraces[static_cast<std::size_t>(chain[k])].indices) {
      const Point3f& p = cloud.points[static_cast<std::size_t>(i)];
      if (std::abs(static_cast<double>(p.z()) - fit.height(p)) <= tolerance) near.back().push_back(i);
    }
  }
  return near;
}

TerracePoints pointers(const std::vector<std::vector<int>>& lists) {
  TerracePoints out;
  for (const std::vector<int>& l : lists) out.push_back(&l);
  return out;
}

/// How a chain is cut into pieces: how steep a piece may be, and whether a piece may leave a
/// fringe of its terraces out (a tight helix twists more across its lane than one plane
/// follows: its inner edge is steeper than its outer one).
struct CutRule {
  double max_incl_rad = 0.0;
  bool trim = false;
  double keep_fraction = 1.0;  ///< a trimmed piece keeps at least this fraction of its terraces' points
};

/// A helix's trimmed piece from terrace `first` of a chain: the longest run of terraces, past
/// `at_least` (the end of the piece that fits whole, or first), whose points near one plane
/// (refitted through them, three rounds) are at least keep_fraction of theirs and half of each
/// terrace's. Two terraces' centres set the run poorly, so a first piece may need three.
/// Returns the piece's last terrace (at_least when no trimmed run is longer).
std::size_t trimmedPiece(const AnalysedCloud& cloud, const std::vector<Terrace>& terraces, const std::vector<int>& chain,
                         const std::vector<double>& depth, const CutRule& rule, std::size_t first, std::size_t at_least,
                         double point_tol, const std::function<bool(const RampFit&)>& fits, RampFit* fit,
                         std::vector<std::vector<int>>* points) {
  constexpr std::size_t kFirstFit = 3;  // a first trimmed piece may need this many terraces
  std::size_t best = at_least;
  double shallowest = depth[static_cast<std::size_t>(chain[first])], deepest = shallowest;
  TerracePoints whole{&terraces[static_cast<std::size_t>(chain[first])].indices};
  for (std::size_t j = first + 1; j < chain.size(); ++j) {
    shallowest = std::min(shallowest, depth[static_cast<std::size_t>(chain[j])]);
    deepest = std::max(deepest, depth[static_cast<std::size_t>(chain[j])]);
    if (deepest > kMaxDepthRatio * shallowest) break;
    whole.push_back(&terraces[static_cast<std::size_t>(chain[j])].indices);
    if (j <= at_least) continue;
    RampFit f = fitRamp(cloud, whole);
    std::vector<std::vector<int>> near;
    for (int round = 0; round < 3; ++round) {
      near = pointsNear(cloud, terraces, chain, first, j, f, point_tol);
      if (std::any_of(near.begin(), near.end(), [](const std::vector<int>& n) { return n.size() < 3; })) break;
      f = fitRamp(cloud, pointers(near));
    }
    near = pointsNear(cloud, terraces, chain, first, j, f, point_tol);
    std::size_t all = 0, in = 0;
    bool each = true;
    for (std::size_t k = first; k <= j; ++k) {
      const std::size_t n = terraces[static_cast<std::size_t>(chain[k])].indices.size();
      all += n;
      in += near[k - first].size();
      each = each && 2 * near[k - first].size() >= n;
    }
    const RampFit trimmed = fitRamp(cloud, pointers(near));
    if (!each || static_cast<double>(in) < rule.keep_fraction * static_cast<double>(all) || !fits(trimmed)) {
      if (best > first || j + 1 >= first + kFirstFit) break;
      continue;
    }
    best = j;
    *fit = trimmed;
    *points = std::move(near);
  }
  return best;
}

/// Stage step 4. Each chain cut, from its foot, into pieces of as many consecutive terraces as
/// one plane fits: each terrace's mean height within centre_tolerance of a step of it, every
/// point within half a step plus surface_tolerance, the terraces about equally deep (one
/// slope; a landing is not a step), no steeper than the rule allows. Where the rule trims, a
/// trimmed piece is tried where no two terraces fit whole, and where one terrace would be left
/// alone at the chain's end (the piece before it takes it); its other points stay where they
/// were.
void cutIntoPieces(const AnalysedCloud& cloud, const std::vector<int>& chain, const std::vector<double>& depth,
                   const TerraceConfig& config, const CutRule& rule, double q, std::vector<Terrace>* terraces,
                   std::vector<Piece>* pieces) {
  const double centre_tol = config.centre_tolerance * q;
  const double point_tol = (0.5 + config.surface_tolerance) * q;
  const std::function<bool(const RampFit&)> fits = [&](const RampFit& f) {
    return f.worst_centre_m <= centre_tol && f.worst_point_m <= point_tol && f.inclinationRad() <= rule.max_incl_rad;
  };
  std::size_t i = 0;
  while (i + 1 < chain.size()) {
    std::size_t best = i;
    RampFit best_fit;
    std::vector<std::vector<int>> best_points;  // a trimmed piece's points, terrace by terrace
    double shallowest = depth[static_cast<std::size_t>(chain[i])], deepest = shallowest;
    TerracePoints whole{&(*terraces)[static_cast<std::size_t>(chain[i])].indices};
    for (std::size_t j = i + 1; j < chain.size(); ++j) {
      shallowest = std::min(shallowest, depth[static_cast<std::size_t>(chain[j])]);
      deepest = std::max(deepest, depth[static_cast<std::size_t>(chain[j])]);
      if (deepest > kMaxDepthRatio * shallowest) break;
      whole.push_back(&(*terraces)[static_cast<std::size_t>(chain[j])].indices);
      const RampFit f = fitRamp(cloud, whole);
      if (!fits(f)) break;
      best = j;
      best_fit = f;
    }
    if (rule.trim && (best == i || best + 2 == chain.size())) {
      best = trimmedPiece(cloud, *terraces, chain, depth, rule, i, best, point_tol, fits, &best_fit, &best_points);
    }
    if (best == i) {
      ++i;
      continue;
    }
    Piece piece;
    piece.terraces.assign(chain.begin() + static_cast<long>(i), chain.begin() + static_cast<long>(best) + 1);
    piece.fit = best_fit;
    for (std::size_t k = 0; k < piece.terraces.size(); ++k) {
      Terrace& t = (*terraces)[static_cast<std::size_t>(piece.terraces[k])];
      t.piece = static_cast<int>(pieces->size());
      if (best_points.empty()) {
        piece.plane.indices.insert(piece.plane.indices.end(), t.indices.begin(), t.indices.end());
        continue;
      }
      const std::vector<int>& taken = best_points[k];
      piece.plane.indices.insert(piece.plane.indices.end(), taken.begin(), taken.end());
      std::vector<int> rest;  // taken is a subsequence of the terrace's points
      std::size_t m = 0;
      for (int idx : t.indices) {
        if (m < taken.size() && taken[m] == idx) ++m;
        else rest.push_back(idx);
      }
      t.indices.swap(rest);
    }
    pieces->push_back(std::move(piece));
    i = best + 1;
  }
}

/// Stage step 5. Where a piece meets a terrace that stays level (the yard it starts from, a
/// landing), the slope it samples runs on half a step into that terrace: the terrace's points
/// there, beside the piece, on the piece's side of where its plane meets their level, are the
/// piece's.
void takeEndStrips(const AnalysedCloud& cloud, const std::map<std::pair<int, int>, int>& contact, int min_contact,
                   double q, std::vector<Terrace>* terraces, std::vector<Piece>* pieces) {
  std::map<int, std::vector<int>> neighbours_of;  // terrace -> terraces it shares a step with
  for (const auto& [pair, cells_touching] : contact) {
    if (cells_touching < min_contact) continue;
    neighbours_of[pair.first].push_back(pair.second);
    neighbours_of[pair.second].push_back(pair.first);
  }
  for (Piece& piece : *pieces) {
    const RampFit& f = piece.fit;
    const Vec3 n = f.normal();
    Eigen::Vector2d across(-n.y(), n.x());
    if (across.norm() < 1e-9) continue;
    across.normalize();
    double lo = 1e300, hi = -1e300;
    for (int i : piece.plane.indices) {
      const double w = across.dot(cloud.points[static_cast<std::size_t>(i)].head<2>().cast<double>());
      lo = std::min(lo, w);
      hi = std::max(hi, w);
    }
    for (int end : {piece.terraces.front(), piece.terraces.back()}) {
      const int end_level = (*terraces)[static_cast<std::size_t>(end)].level;
      for (int nb : neighbours_of[end]) {
        Terrace& t = (*terraces)[static_cast<std::size_t>(nb)];
        if (t.piece >= 0 || std::abs(t.level - end_level) != 1) continue;
        std::vector<int> keep;
        for (int i : t.indices) {
          const Point3f& p = cloud.points[static_cast<std::size_t>(i)];
          const double w = across.dot(p.head<2>().cast<double>());
          // Below the piece's end the slope lies above the terrace, above it below.
          const double above = (f.height(p) - static_cast<double>(p.z())) * (t.level < end_level ? 1.0 : -1.0);
          if (w >= lo && w <= hi && above >= 0.0 && above <= 0.5 * q + 1e-3) {
            piece.plane.indices.push_back(i);
          } else {
            keep.push_back(i);
          }
        }
        t.indices.swap(keep);
      }
    }
  }
}

/// Stage step 6. The pieces take their points from the planes and the clutter they were in (a
/// plane left smaller than a plane may be goes to the clutter) and join the traversable planes.
void moveIntoPieces(const AnalysedCloud& cloud, const ClassifyConfig& classify, double q, std::vector<Piece>* pieces,
                    ClassifiedPlanes* planes) {
  std::vector<char> taken(cloud.points.size(), 0);
  for (const Piece& piece : *pieces) {
    for (int i : piece.plane.indices) taken[static_cast<std::size_t>(i)] = 1;
  }
  std::vector<PlaneCandidate> kept;
  for (PlaneCandidate& p : planes->traversable) {
    std::vector<int> rest;
    for (int i : p.indices) {
      if (!taken[static_cast<std::size_t>(i)]) rest.push_back(i);
    }
    if (rest.size() == p.indices.size()) {
      kept.push_back(std::move(p));
      continue;
    }
    p.indices.swap(rest);
    if (p.indices.empty()) continue;
    detail::fitPlane(cloud, &p);
    if (detail::projectedArea(cloud, p, detail::kAreaCellM) < classify.min_plane_area_m2) {
      planes->clutter.insert(planes->clutter.end(), p.indices.begin(), p.indices.end());
    } else {
      kept.push_back(std::move(p));
    }
  }
  planes->traversable.swap(kept);
  std::vector<int> clutter;
  for (int i : planes->clutter) {
    if (!taken[static_cast<std::size_t>(i)]) clutter.push_back(i);
  }
  std::sort(clutter.begin(), clutter.end());
  std::vector<PlaneCandidate> ramps;
  for (Piece& piece : *pieces) {
    PlaneCandidate& p = piece.plane;
    std::sort(p.indices.begin(), p.indices.end());
    p.fixed_normal = piece.fit.normal();
    detail::fitPlane(cloud, &p);
    p.kind = p.inclination_rad < classify.floor_max_deg * kDeg ? PlaneKind::kFloor : PlaneKind::kRamp;
    ramps.push_back(std::move(p));
  }
  // The sawtooth's corners the normal filter left in the clutter lie on the pieces too.
  detail::absorbPoints(cloud, 0.5 * q + 0.02, 0.5 * q + 0.02, 3, 3, &ramps, &clutter);
  planes->clutter.swap(clutter);
  for (PlaneCandidate& p : ramps) planes->traversable.push_back(std::move(p));
}

}  // namespace

TerraceCounts mergeTerraceRamps(const AnalysedCloud& cloud, const TerraceConfig& config, const ClassifyConfig& classify,
                                ClassifiedPlanes* planes) {
  TerraceCounts counts;
  double z0 = 0.0;
  const double q = heightQuantum(cloud, config, &z0);
  if (q <= 0.0) return counts;
  counts.quantum_m = q;
  const double g = std::max(detail::medianSpacing(cloud), 1e-3);  // the lattice's horizontal step
  TerraceGrid grid;
  std::vector<Terrace> terraces = buildTerraces(cloud, *planes, config, q, z0, g, &grid);
  counts.terraces = static_cast<int>(terraces.size());
  const std::map<std::pair<int, int>, int> contact = stepLengths(grid);
  const int min_contact = std::max(2, static_cast<int>(std::ceil(config.min_step_length_m / g)));
  std::vector<double> depth(terraces.size(), 0.0);
  for (std::size_t t = 0; t < terraces.size(); ++t) {
    if (terraces[t].indices.size() >= 3) depth[t] = detail::minorHorizontalExtent(cloud, terraces[t].indices);
  }
  // Straight chains of terraces at least min_tread_cells deep; where a chain of shallower
  // terraces (down to min_helix_tread_cells) turns like a helix, it replaces the chains it
  // overlaps (no straight stair flight turns).
  const double max_incl = classify.max_traversable_deg * kDeg;
  std::vector<std::pair<std::vector<int>, CutRule>> cuts;
  std::vector<char> in_helix(terraces.size(), 0);
  if (config.min_helix_tread_cells > 0.0 && config.min_helix_tread_cells < config.min_tread_cells) {
    const CutRule helix{std::min(max_incl, std::atan(q / (config.min_helix_tread_cells * g))), config.helix_keep_fraction < 1.0,
                        config.helix_keep_fraction};
    for (std::vector<int>& chain : chainTerraces(terraces, depth, contact, min_contact, config, config.min_helix_tread_cells, g)) {
      if (chainTurnDeg(cloud, terraces, chain) < config.min_helix_turn_deg) continue;
      for (int t : chain) in_helix[static_cast<std::size_t>(t)] = 1;
      cuts.emplace_back(std::move(chain), helix);
    }
  }
  const CutRule straight{std::min(max_incl, std::atan(q / (config.min_tread_cells * g))), false};
  for (std::vector<int>& chain : chainTerraces(terraces, depth, contact, min_contact, config, config.min_tread_cells, g)) {
    if (std::none_of(chain.begin(), chain.end(), [&](int t) { return in_helix[static_cast<std::size_t>(t)] != 0; })) {
      cuts.emplace_back(std::move(chain), straight);
    }
  }
  std::vector<Piece> pieces;
  for (const auto& [chain, rule] : cuts) {
    ++counts.chains;
    cutIntoPieces(cloud, chain, depth, config, rule, q, &terraces, &pieces);
  }
  if (pieces.empty()) return counts;
  takeEndStrips(cloud, contact, min_contact, q, &terraces, &pieces);
  moveIntoPieces(cloud, classify, q, &pieces, planes);
  counts.pieces = static_cast<int>(pieces.size());
  return counts;
}

}  // namespace planemap::compiler
