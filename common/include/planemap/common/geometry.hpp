#pragma once
// Small geometry shared by the compiler, the runtime and the scene generator.
#include <string>

#include "planemap/common/types.hpp"

namespace planemap {

/// Signed area of a simple polygon [m^2]; positive when counter-clockwise.
double signedArea(const Vec2List& polygon);

/// True if p is inside the simple polygon (even-odd rule; points on an edge may go either way).
bool pointInPolygon(const Vec2List& polygon, const Vec2& p);

/// Distance from p to the segment ab [m].
double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b);
double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b);

/// A right-handed plane frame: z = unit normal (flipped to point up), x = the given direction
/// projected into the plane (for a level plane with no direction: world x), origin at `origin`.
Isometry3 makePlaneFrame(const Vec3& normal, const Vec3& x_hint, const Vec3& origin);

/// Steepest ascent direction in a plane with upward unit normal n: the in-plane direction
/// whose z component grows fastest. Zero for a level plane.
Vec3 ascentDirection(const Vec3& normal);

/// Inclination of a plane with unit normal n: angle to the world z axis, in [0, pi/2] [rad].
double inclinationRad(const Vec3& normal);

/// Where on the line e0 + eta (e1 - e0), eta in [0, 1], the robot may switch from plane a to
/// plane b (frames with z = normal): where its projections onto the two planes lie at most
/// max_gap_m apart. On a crease (the line on both planes) that is the whole line; on a seam
/// between two pieces of a curved ramp, which part towards its ends, a stretch of it. Returns
/// false (and the eta of the smallest gap in both) when no point is that close.
bool switchGate(const Isometry3& a, const Isometry3& b, const Vec3& e0, const Vec3& e1, double max_gap_m, double* eta_lo,
                double* eta_hi);

/// Parses "x,y,z" (three finite numbers, commas, nothing after) into `out`.
bool parseVec3(const std::string& text, Vec3* out);

}  // namespace planemap
