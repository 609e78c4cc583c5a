#pragma once
// The trajectory optimisation of Sec. IV-C/D as a nonlinear program over plain arrays, with
// analytic first derivatives. Ipopt (runtime/src/ipopt_solve.cpp) drives it; tests drive it
// against finite differences.
//
// Variables, in order:
//   knots k = 0..M:   θ, θ̇, θ̈, s, ṡ, s̈            (6 per knot; quintic Hermite data, so θ and s are C²)
//   segments k:       T_k                          (duration, bounded, no bijection needed)
//   free knots:       x, y in the knot's plane     (multiple shooting: the knots inside a plane's part)
//   switches:         η_i ∈ [0, 1]                 (crossing point on connection line i, Eq. η)
// Constraints, per segment (each normalised so that the limit is 1):
//   shooting (=0):    end − start − Simpson ∫ ṡ (cos, sin)(θ − Δθ) dt, in the plane frame [m]
//   arc length:       |s_{k+1} − s_k| ≤ max_segment_length_m (keeps the nodes dense along the path)
//   ESDF (≥ 1):       E(x, y) / d_s at the even Simpson nodes (bilinear ESDF)
//   coupling (≤ 1):   ±ω/ω_M + v/V(φ)  and  ±ω/ω_M − v/V(φ + π)   at every node (Eq. vmax and C_m±)
//   acceleration:     |s̈| / a_max ≤ 1                              at every node
//   stair (≤ 1):      sin²φ / sin²θ_s                              at every node on a stair plane
// Objective: Σ_k ∫ W_θ θ⃛² + W_s s⃛² dt + ε_T Σ_k T_k.
#include <memory>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/runtime/planner_config.hpp"
#include "planemap/runtime/trajectory.hpp"

namespace planemap::runtime {

/// The most Simpson intervals per segment (optimizer.simpson_intervals).
inline constexpr int kMaxSimpsonIntervals = 64;

/// What the search hands the optimiser.
struct MsProblemSpec {
  std::vector<int> planes;            ///< the plane of each part, in order
  std::vector<int> connections;       ///< the connection crossed between part i and i + 1
  std::vector<int> segments_per_part;  ///< how many segments each part has (≥ 1)
  Vec2 start_xy = Vec2::Zero();  ///< start position in the first plane's frame [m]
  Vec2 goal_xy = Vec2::Zero();   ///< goal position in the last plane's frame [m]
  double start_theta = 0.0;      ///< θ at the start (world-yaw-like, continuous) [rad]
  double start_omega = 0.0;      ///< [rad/s]
  double start_v = 0.0;          ///< [m/s]
  double goal_theta = 0.0;       ///< [rad]
  /// Per segment (or empty): where the searched path itself keeps less than d_s +
  /// clearance_margin_m (a door or a landing no wider than the safety distance allows), the
  /// least ESDF that segment's clearance rows ask for [m]; min'd with d_s + clearance_margin_m.
  std::vector<double> clearance_floor_m;
  /// Per segment (or empty): its longest arc length, min'd with max_segment_length_m; short
  /// where the floor is lowered, so that the knots stay where the rows are dense [m].
  std::vector<double> max_length_m;
};

class MsProblem {
 public:
  /// One thread at a time: the evaluations share scratch space (so that they allocate nothing).
  MsProblem(const Map& map, MsProblemSpec spec, const RobotLimits& limits, const OptimizerConfig& config);
  ~MsProblem();
  MsProblem(MsProblem&&) noexcept;

  int numVariables() const { return num_vars_; }
  int numConstraints() const { return static_cast<int>(rows_.size()); }
  int numJacobianNonzeros() const { return static_cast<int>(jac_cols_.size()); }
  int numSegments() const { return static_cast<int>(segments_.size()); }

  void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const;
  /// Objective and (optionally) its gradient.
  double objective(const double* x, double* gradient) const;
  /// Constraint values and (optionally) the Jacobian values in the order of jacobianStructure().
  void constraints(const double* x, double* g, double* jacobian_values) const;
  void jacobianStructure(int* rows, int* cols) const;
  /// Hessian of the Lagrangian σ f + Σ λ_r g_r, lower triangle, one dense block per segment
  /// over its 13 dynamics variables (blocks overlap at shared knots; Ipopt sums duplicate
  /// entries). Analytic: every node quantity is linear in the segment's Hermite data with
  /// coefficients that are powers of its duration.
  int numHessianNonzeros() const { return static_cast<int>(hess_rows_.size()); }
  void hessianStructure(int* rows, int* cols) const;
  void hessianValues(const double* x, double sigma, const double* lambda, double* values) const;

  /// Index helpers for initial guesses and tests.
  int knotVar(int knot, int component) const { return 6 * knot + component; }  ///< 0..5: θ θ̇ θ̈ s ṡ s̈
  int durationVar(int segment) const { return 6 * (num_knots_) + segment; }
  /// First of the two position variables of knot k, or -1 if the knot's position is not free.
  int positionVar(int knot) const { return knot_pos_var_[static_cast<std::size_t>(knot)]; }
  int etaVar(int sw) const { return eta_base_ + sw; }
  /// The range of switch sw's crossing variable: where the two planes meet on its connection
  /// line (all of a crease; a stretch of a seam), within [0, 1].
  void etaRange(int sw, double* lo, double* hi) const;
  int numKnots() const { return num_knots_; }
  int simpsonIntervals() const { return config_.simpson_intervals; }
  /// Where variable i sits along the trajectory (knot k's position or crossing point 4k, its
  /// Hermite data 4k + 1, segment k's duration 4k + 2): the KKT solver's elimination order,
  /// so that its matrix is banded in time.
  double orderKey(int var) const { return order_key_[static_cast<std::size_t>(var)]; }
  /// Position of the end of segment k in its plane's frame, for the given x.
  Vec2 segmentEnd(const double* x, int segment) const;
  /// Kind of each constraint row, for reporting.
  enum class RowKind : unsigned char { kShooting, kEsdf, kCoupling, kAccel, kStair, kArcLength };
  RowKind rowKind(int row) const { return rows_[static_cast<std::size_t>(row)].kind; }
  /// What a row constrains: its kind, segment, Simpson node and variant (shooting x/y, coupling 0..3).
  struct RowId {
    RowKind kind;
    int segment, node, variant;
  };
  RowId rowId(int row) const {
    const Row& r = rows_[static_cast<std::size_t>(row)];
    return {r.kind, r.segment, r.node, r.variant};
  }

  Trajectory trajectory(const double* x) const;
  const MsProblemSpec& spec() const { return spec_; }

 private:
  struct PosRef {        // pos = c + A * x[vars]
    Vec2 c = Vec2::Zero();
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    int var[2] = {-1, -1};
    int nvar = 0;
  };
  struct Segment {
    int plane = 0;
    double yaw_offset = 0.0;
    double inclination = 0.0;
    bool stair = false;
    PosRef start, end;
    bool starts_part = false;  // first segment after a plane switch: its node 0 is constrained too
    std::vector<int> local;  // global indices: 13 dynamics vars, then start vars, then end vars
    int row_begin = 0, row_end = 0;  // its constraint rows
    int hess_begin = 0;              // its Hessian block
  };
  struct Row {
    RowKind kind;
    int segment;
    int node;       // Simpson node (0..N)
    int variant;    // shooting: 0 x / 1 y; coupling: 0..3
    int jac_begin;  // first Jacobian entry
    int nlocal;     // how many of the segment's local vars it uses (13, 13+start, or all)
  };

  Vec2 evalPos(const PosRef& ref, const double* x) const;
  void buildHessianStructure();
  struct NodeEval;  // ms_nodes.hpp
  struct Scratch;
  /// Fills the node quantities of segment k (simpson_intervals + 1 of them).
  void evalSegment(const double* x, int k, NodeEval* nodes) const;
  void evalRow(const Row& row, const NodeEval& node, const Vec2& start, const Vec2& end, double* value,
               double* grad, const Vec2* frozen_esdf_gradient) const;
  /// Segment k's share of the objective and its gradient over the 13 dynamics variables.
  double segmentObjective(const double* x, int k, double* grad13) const;
  /// Segment k's 13×13 block of the Hessian of the Lagrangian (row-major), from its nodes at x.
  void segmentHessian(const double* x, int k, double sigma, const double* lambda, const NodeEval* nodes,
                      double* block) const;

  const Map& map_;
  MsProblemSpec spec_;
  RobotLimits limits_;
  OptimizerConfig config_;
  int num_knots_ = 0;
  int num_vars_ = 0;
  int eta_base_ = 0;
  std::vector<int> knot_pos_var_;
  std::vector<double> order_key_;
  std::vector<Segment> segments_;
  std::vector<Row> rows_;
  std::vector<int> jac_rows_, jac_cols_;
  std::vector<int> hess_rows_, hess_cols_;
  /// Per Simpson node i, rows 3i + m with row · (τ-data) = d^m p/dτ^m at τ = i/N.
  std::vector<Eigen::Matrix<double, 6, 1>, Eigen::aligned_allocator<Eigen::Matrix<double, 6, 1>>> node_rows_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace planemap::runtime
