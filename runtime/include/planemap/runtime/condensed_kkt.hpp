#pragma once
// The interior-point step's linear system (Ipopt's augmented system), condensed and factorised
// without pivoting in a fixed, block-banded order. Plain arrays in, plain arrays out: the Ipopt
// adapter (runtime/src/condensed_aug_solver.cpp) feeds it, the tests check it against dense
// linear algebra.
//
// The augmented system, x variables, s slacks, c equality and d inequality rows:
//
//   [ W_f W + D_x + δ_x I   0               J_cᵀ            J_dᵀ          ] [x]   [r_x]
//   [ 0                     D_s + δ_s I     0               −I            ] [s] = [r_s]
//   [ J_c                   0               D_c − δ_c I     0             ] [c]   [r_c]
//   [ J_d                   −I              0               D_d − δ_d I   ] [d]   [r_d]
//
// The s and d rows are diagonal blocks and are eliminated exactly, row by row: with
// Σ = D_s + δ_s ≥ 0 and E_d = D_d − δ_d ≤ 0, σ = Σ / (1 − Σ E_d),
//   K = [ H  J_cᵀ ; J_c  E_c ],  H = W_f W + D_x + δ_x I + J_dᵀ diag(σ) J_d,  E_c = D_c − δ_c I,
// of n + m_c rows. Each eliminated pair (s_i, d_i) has one positive and one negative pivot, so
// the full system has exactly m_d more negative eigenvalues than K. K is then transformed by the
// congruence T = [I 0; α J_c I] (TᵀKT adds J_cᵀ (2α + α² E_c) J_c to H), which changes no
// eigenvalue's sign (Sylvester) but gives variables that only the equality rows constrain (a
// free knot's position has no curvature of its own) a nonzero pivot. TᵀKT is factorised as
// L D Lᵀ with 1×1 pivots in a fixed order, each equality row right after the last of its
// variables: its inertia is the signs of D. A zero or non-finite pivot (a matrix that needs
// pivoting, or is singular) is reported, not worked around: the caller hands that matrix to a
// pivoting solver. Storage is the matrix's envelope (the band from each row's first nonzero to
// its diagonal), so a chain of segments ordered in time costs O(rows · band²) to factorise and
// O(rows · band) to solve, with no allocation after analyse().
#include <cstddef>
#include <vector>

namespace planemap::runtime {

/// Where the nonzeros are (0-based); all entries of one d row (c row) may come in any order.
struct KktPattern {
  int n = 0;    ///< x variables
  int m_c = 0;  ///< equality rows
  int m_d = 0;  ///< inequality rows (each with its slack)
  std::vector<int> w_row, w_col;    ///< W's triplets, one triangle (either), duplicates summed
  std::vector<int> jc_row, jc_col;  ///< J_c's triplets, duplicates summed
  std::vector<int> jd_row, jd_col;  ///< J_d's triplets, duplicates summed
  /// The elimination order of the x variables: x_i goes at rank order_key[i] (ties keep index
  /// order); empty: 0..n−1. Equality rows go right after the last of their variables.
  std::vector<double> order_key;
};

/// The numbers, in the pattern's triplet order. A null vector is zero.
struct KktValues {
  const double* w = nullptr;
  double w_factor = 1.0;
  const double* d_x = nullptr;
  double delta_x = 0.0;
  const double* d_s = nullptr;
  double delta_s = 0.0;
  const double* jc = nullptr;
  const double* d_c = nullptr;
  double delta_c = 0.0;
  const double* jd = nullptr;
  const double* d_d = nullptr;
  double delta_d = 0.0;
};

struct CondensedKktConfig {
  /// A pivot smaller than this fraction of the largest entry in its row of TᵀKT (or not
  /// finite) fails the factorisation.
  double pivot_tolerance = 1e-13;
  /// After a solve, one step of iterative refinement when the residual of the condensed system
  /// exceeds this fraction of ‖A‖∞‖z‖∞ + ‖r‖∞; if it still does, the solve is reported inaccurate.
  double refine_tolerance = 1e-10;
  /// α of the congruence, relative: α = weight · median|H_ii| / median_r ‖J_c,r‖² (H's 1 when
  /// it is 0), at most 1 / (2 max|E_c|).
  double congruence_weight = 1.0;
};

/// What the solver did during one optimisation (the Ipopt adapter counts).
struct KktSolverStats {
  int condensed_factorizations = 0;
  int fallback_factorizations = 0;  ///< matrices a pivoting solver (MUMPS) factorised instead
  int solves = 0;                   ///< right-hand sides solved with the condensed factor
  int refinements = 0;              ///< of those, how many took a refinement step
  double max_relative_residual = 0.0;
};

class CondensedKkt {
 public:
  enum class Factor { kOk, kZeroPivot, kBadValues };

  explicit CondensedKkt(CondensedKktConfig config = {}) : config_(config) {}

  /// Builds the envelope and the scatter maps; allocates. Throws std::invalid_argument on an
  /// index out of range.
  void analyse(const KktPattern& pattern);
  /// Replaces W's pattern without a new analysis; false (nothing changed) when an entry lies
  /// outside the envelope analyse() built (then analyse again with it).
  bool setW(const std::vector<int>& w_row, const std::vector<int>& w_col);
  /// Condenses and factorises. kBadValues: a negative Σ, 1 − Σ E_d ≤ 0 or a non-finite entry.
  Factor factor(const KktValues& values);
  /// Negative eigenvalues of the whole augmented system (valid after kOk).
  int negativeEigenvalues() const { return neg_d_ + pattern_.m_d; }
  /// Solves the augmented system for one right-hand side; false when the refined solution is
  /// still inaccurate. Any output may alias its input.
  bool solve(const double* r_x, const double* r_s, const double* r_c, const double* r_d, double* x, double* s,
             double* c, double* d);

  int rows() const { return static_cast<int>(first_.size()); }  ///< n + m_c
  std::size_t envelopeSize() const { return a_.size(); }        ///< stored entries of the factor
  double lastRelativeResidual() const { return last_residual_; }
  int refinementSteps() const { return refinements_; }
  double alpha() const { return alpha_; }

 private:
  struct Groups {  // the rows of a J with the same columns
    std::vector<int> col_begin, cols;    // per group, its columns (increasing)
    std::vector<int> row_begin, rows;    // per group, its rows
    std::vector<int> pair_begin, pair_at;  // per group, the envelope index of each column pair (a ≤ b)
  };
  static void buildGroups(const std::vector<int>& begin, const std::vector<int>& cols, int rows, Groups* g);
  /// a_ += Σ_r weight_r J_rᵀ J_r over the rows of J (values in CSR order of `begin`).
  void addOuterProducts(const Groups& g, const std::vector<int>& begin, const std::vector<double>& values,
                        const std::vector<double>& weight);
  int entryIndex(int row, int col) const;  // envelope index of (max, min)
  void multiply(const std::vector<double>& z, std::vector<double>* out) const;  // A z (A = the factored TᵀKT)
  void backsolve(std::vector<double>* z) const;                               // z ← A⁻¹ z with L, D

  CondensedKktConfig config_;
  KktPattern pattern_;
  std::vector<int> pos_x_, pos_c_;         // elimination rank of each x and each c row
  std::vector<int> first_;                  // first column of each row
  std::vector<long> offset_;                // where each row's envelope starts in a_/l_
  std::vector<double> a_, l_, d_, row_max_, row_sum_;
  // Scatter maps into the envelope. The J rows are grouped (CSR over each row's distinct
  // columns, `*_entries_`); `*_slot_` sends each triplet to its entry.
  std::vector<int> w_at_, diag_x_, diag_c_, jc_at_;
  std::vector<int> jd_begin_, jd_entries_, jd_slot_;
  std::vector<int> jc_begin_, jc_entries_, jc_slot_;
  std::vector<int> jd_pos_, jc_pos_;  // the elimination position of each entry's column
  Groups jd_groups_, jc_groups_;
  std::vector<double> block_, gather_, gather_w_;  // a group's outer-product sum and its rows
  // Values kept between factor() and solve().
  std::vector<double> sigma_, tau_, ec_, kappa_, jc_v_, jd_v_, e_d_;
  int neg_d_ = 0;
  double alpha_ = 0.0;
  std::vector<double> rhs_, z_, res_, delta_, work_, jdx_;
  double a_norm_ = 0.0;
  double last_residual_ = 0.0;
  int refinements_ = 0;
};

}  // namespace planemap::runtime
