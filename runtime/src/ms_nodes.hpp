#pragma once
// What one Simpson node of a segment holds (MsProblem's evaluation and Hessian share it).
#include <Eigen/Core>
#include <vector>

#include "planemap/common/types.hpp"
#include "planemap/runtime/ms_problem.hpp"

namespace planemap::runtime {

using Vec13 = Eigen::Matrix<double, 13, 1>;

/// A segment's 13 dynamics variables, locally: θ data at 0, 1, 2, 6, 7, 8 (knot k, then k + 1),
/// s data at 3, 4, 5, 9, 10, 11, the duration at 12.
inline constexpr int kTheta[6] = {0, 1, 2, 6, 7, 8};
inline constexpr int kArc[6] = {3, 4, 5, 9, 10, 11};
inline constexpr int kT = 12;
/// The power of T in the time scaling S(T) of each Hermite datum (value, rate, second rate).
inline constexpr int kPowerOfT[6] = {0, 1, 2, 0, 1, 2};

struct MsProblem::NodeEval {
  double theta, omega, v, a;
  double arc_delta;  // s at the segment's end minus s at its start
  Vec13 d_theta, d_omega, d_v, d_a;
  Vec2 q;                                 // the integrand ṡ (cos, sin)(θ − Δθ) at this node
  Eigen::Matrix<double, 2, 13> d_q;
  Vec2 integral;                          // ∫ from the segment start to this node (even nodes)
  Eigen::Matrix<double, 2, 13> d_integral;
};

/// Scratch space of one MsProblem (so that an iteration allocates nothing).
struct MsProblem::Scratch {
  std::vector<NodeEval, Eigen::aligned_allocator<NodeEval>> nodes;
  std::vector<Vec2, Eigen::aligned_allocator<Vec2>> frozen;  // per row: the ESDF gradient held
  std::vector<double> x;                                     // a copy of x
};

}  // namespace planemap::runtime
