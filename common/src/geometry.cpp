#include "planemap/common/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace planemap {

double signedArea(const Vec2List& polygon) {
  double a = 0.0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = polygon[i];
    const Vec2& q = polygon[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

bool pointInPolygon(const Vec2List& polygon, const Vec2& p) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

template <typename V>
static double segmentDistance(const V& p, const V& a, const V& b) {
  const V ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) { return segmentDistance(p, a, b); }
double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) { return segmentDistance(p, a, b); }

Isometry3 makePlaneFrame(const Vec3& normal, const Vec3& x_hint, const Vec3& origin) {
  Vec3 z = normal.normalized();
  if (z.z() < 0.0) z = -z;
  Vec3 x = x_hint - x_hint.dot(z) * z;
  if (x.norm() < 1e-9) {
    x = Vec3::UnitX() - z.x() * z;
    if (x.norm() < 1e-9) x = Vec3::UnitY() - z.y() * z;
  }
  x.normalize();
  const Vec3 y = z.cross(x);
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = origin;
  return T;
}

Vec3 ascentDirection(const Vec3& normal) {
  Vec3 n = normal.normalized();
  if (n.z() < 0.0) n = -n;
  Vec3 up = Vec3::UnitZ() - n.z() * n;  // world z projected into the plane
  const double len = up.norm();
  if (len < 1e-6) return Vec3::Zero();
  return up / len;
}

double inclinationRad(const Vec3& normal) {
  const double c = std::abs(normal.normalized().z());
  return std::acos(std::clamp(c, 0.0, 1.0));
}

bool switchGate(const Isometry3& a, const Isometry3& b, const Vec3& e0, const Vec3& e1, double max_gap_m, double* eta_lo,
                double* eta_hi) {
  // The offset between the two projections of X is linear in eta: j0 + eta j1.
  auto offset = [&](const Vec3& x) {
    const Vec3 na = a.linear().col(2), nb = b.linear().col(2);
    return Vec3(nb.dot(x - b.translation()) * nb - na.dot(x - a.translation()) * na);
  };
  const Vec3 j0 = offset(e0), j1 = offset(e1) - j0;
  const double A = j1.squaredNorm(), B = 2.0 * j0.dot(j1), C = j0.squaredNorm() - max_gap_m * max_gap_m;
  if (A < 1e-18) {  // the same offset everywhere
    *eta_lo = 0.0, *eta_hi = 1.0;
    return C <= 0.0;
  }
  const double closest = std::clamp(-B / (2.0 * A), 0.0, 1.0);
  const double disc = B * B - 4.0 * A * C;
  if (disc >= 0.0) {
    const double r = std::sqrt(disc);
    *eta_lo = std::max(0.0, (-B - r) / (2.0 * A));
    *eta_hi = std::min(1.0, (-B + r) / (2.0 * A));
    if (*eta_lo <= *eta_hi) return true;
  }
  *eta_lo = *eta_hi = closest;
  return false;
}

bool parseVec3(const std::string& text, Vec3* out) {
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  double x, y, z;
  std::string rest;
  if (!(in >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',' || (in >> rest)) return false;
  const Vec3 v(x, y, z);
  if (!v.allFinite()) return false;
  *out = v;
  return true;
}

}  // namespace planemap
