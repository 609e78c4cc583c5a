#pragma once
// The absolute value |H| = V |Λ| Vᵀ of a symmetric matrix (its negative eigenvalues flipped, as
// in saddle-free Newton): what the trajectory NLP's Hessian blocks are made semidefinite with.
#include <Eigen/Core>

namespace planemap::runtime {

/// Replaces the symmetric 13×13 *H by |H| (equal to a full eigendecomposition's V |Λ| Vᵀ to
/// rounding; eigenvalues above −1e-14 max|λ| are left as they are). Allocates nothing.
void flipNegativeEigenvalues(Eigen::Matrix<double, 13, 13>* H);

}  // namespace planemap::runtime
