// Orthonormal bases of the row space and of the nullspace of the 6 × m base
// block R_b, from its SVD, without heap allocation. Internal to stance_contact.
#pragma once

#include <Eigen/Householder>
#include <Eigen/SVD>

#include "stance/core/types.hpp"

namespace stance::contact::internal {

enum class Subspace { kRowSpace, kNullspace };

/// Writes an orthonormal basis of the row space (rank r columns) or of the
/// nullspace (m − r columns) of R_b into the first columns of `basis`
/// (m × 6 suffices for the row space, m × m for the nullspace) and returns the
/// number of columns written. The rank counts singular values above
/// rank_tolerance · σ_max.
///
/// For m > 6 this is the R-SVD: a Householder QR R_bᵀ = Q [R₆; 0] (reflectors
/// kept in `householder`, m × 6), then the SVD R₆ = U Σ Vᵀ of the 6 × 6
/// factor, so that the right singular vectors of R_b are Q [U; 0]: the row
/// space is spanned by Q [U_{:,:r}; 0], the nullspace by Q [U_{:,r:}, 0; 0, I].
/// For m ≤ 6 the SVD of R_bᵀ is direct. `work` has room for m doubles.
template <typename RbType>
Index SubspaceBySvd(const RbType& R_b, double rank_tolerance, Subspace which,
                    MatrixMap& householder, MatrixMap& basis, double* work) {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  const Index m = R_b.cols();
  auto rank_of = [&](const auto& sigma) {
    Index r = 0;
    for (Index i = 0; i < sigma.size(); ++i) {
      if (sigma[i] > rank_tolerance * sigma[0]) ++r;
    }
    return r;
  };
  if (m <= 6) {
    const Small Rt = R_b.transpose();
    const Eigen::JacobiSVD<Small> svd(Rt, Eigen::ComputeFullU);
    const Index r = rank_of(svd.singularValues());
    if (which == Subspace::kRowSpace) {
      basis.leftCols(r) = svd.matrixU().leftCols(r);
      return r;
    }
    basis.leftCols(m - r) = svd.matrixU().rightCols(m - r);
    return m - r;
  }
  householder = R_b.transpose();
  double tau[6];
  Matrix6 R6 = Matrix6::Zero();
  for (Index k = 0; k < 6; ++k) {
    double beta = 0.0;
    householder.col(k).tail(m - k).makeHouseholderInPlace(tau[k], beta);
    R6(k, k) = beta;
    if (k < 5) {
      householder.block(k, k + 1, m - k, 5 - k)
          .applyHouseholderOnTheLeft(householder.col(k).tail(m - k - 1), tau[k], work);
      R6.row(k).tail(5 - k) = householder.row(k).segment(k + 1, 5 - k);
    }
  }
  const Eigen::JacobiSVD<Matrix6> svd(R6, Eigen::ComputeFullU);
  const Index r = rank_of(svd.singularValues());
  const Index cols = which == Subspace::kRowSpace ? r : m - r;
  auto Y = basis.leftCols(cols);
  Y.setZero();
  if (which == Subspace::kRowSpace) {
    Y.topRows(6) = svd.matrixU().leftCols(r);
  } else {
    Y.topLeftCorner(6, 6 - r) = svd.matrixU().rightCols(6 - r);
    Y.bottomRightCorner(m - 6, m - 6).setIdentity();
  }
  // Q Y = H₀ (H₁ (⋯ (H₅ Y))), one reflector at a time.
  for (Index k = 5; k >= 0; --k) {
    Y.bottomRows(m - k).applyHouseholderOnTheLeft(householder.col(k).tail(m - k - 1), tau[k], work);
  }
  return cols;
}

}  // namespace stance::contact::internal
