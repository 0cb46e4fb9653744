// LU factorization with partial pivoting on caller-owned storage (no heap),
// for the basis matrices of Lemke's algorithm. Internal to stance_lcp.
#pragma once

#include <cmath>

#include "stance/core/types.hpp"

namespace stance::lcp::internal {

/// Factors A (n × n, overwritten by L\U) in place: P A = L U. perm[i] is the
/// original row now in row i. Returns the ratio min|U_ii| / max|U_ii|
/// (0 for an exactly singular matrix), a cheap conditioning indicator.
template <typename MatrixType>
double LuFactor(MatrixType& A, int* perm) {
  const Index n = A.rows();
  for (Index i = 0; i < n; ++i) perm[i] = static_cast<int>(i);
  double umax = 0.0, umin = INFINITY;
  for (Index k = 0; k < n; ++k) {
    Index p = k;
    double best = std::abs(A(k, k));
    for (Index i = k + 1; i < n; ++i) {
      const double a = std::abs(A(i, k));
      if (a > best) best = a, p = i;
    }
    umax = std::max(umax, best);
    umin = std::min(umin, best);
    if (best == 0.0) return 0.0;
    if (p != k) {
      A.row(k).swap(A.row(p));
      std::swap(perm[k], perm[p]);
    }
    const double inv = 1.0 / A(k, k);
    const Index rest = n - k - 1;
    if (rest > 0) {
      A.col(k).tail(rest) *= inv;
      A.bottomRightCorner(rest, rest).noalias() -= A.col(k).tail(rest) * A.row(k).tail(rest);
    }
  }
  return n == 0 ? 1.0 : umin / umax;
}

/// Solves A x = b in place (b becomes x) with the factors of LuFactor.
/// `scratch` has room for n doubles.
template <typename MatrixType, typename VectorType>
void LuSolveInPlace(const MatrixType& LU, const int* perm, VectorType& b, double* scratch) {
  const Index n = LU.rows();
  for (Index i = 0; i < n; ++i) scratch[i] = b[perm[i]];
  Eigen::Map<VectorX> y(scratch, n);
  LU.template triangularView<Eigen::UnitLower>().solveInPlace(y);
  LU.template triangularView<Eigen::Upper>().solveInPlace(y);
  b = y;
}

}  // namespace stance::lcp::internal
