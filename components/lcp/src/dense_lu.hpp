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

// The solves below are plain loops: the bases of Lemke's algorithm on
// contact problems are small (k ≤ 15 in the low-rank solver), where the call
// and dispatch overhead of Eigen's triangular solvers outweighed their
// arithmetic (about a fifth of a cold 40-contact Phase I went there).

/// Solves A x = b in place (b becomes x) with the factors of LuFactor.
/// `scratch` has room for n doubles.
template <typename MatrixType, typename VectorType>
void LuSolveInPlace(const MatrixType& LU, const int* perm, VectorType& b, double* scratch) {
  const Index n = LU.rows();
  double* y = scratch;
  for (Index i = 0; i < n; ++i) y[i] = b[perm[i]];
  for (Index j = 0; j < n; ++j) {  // L y = P b, L unit lower, by columns
    const double yj = y[j];
    if (yj != 0.0) {
      for (Index i = j + 1; i < n; ++i) y[i] -= LU(i, j) * yj;
    }
  }
  for (Index j = n - 1; j >= 0; --j) {  // U x = y, by columns
    const double xj = y[j] / LU(j, j);
    y[j] = xj;
    if (xj != 0.0) {
      for (Index i = 0; i < j; ++i) y[i] -= LU(i, j) * xj;
    }
  }
  for (Index i = 0; i < n; ++i) b[i] = y[i];
}

/// Solves Aᵀ y = g in place (g becomes y) with the factors P A = L U of
/// LuFactor: Uᵀ s = g, Lᵀ t = s, y = Pᵀ t. `scratch` has room for n doubles.
template <typename MatrixType, typename VectorType>
void LuSolveTransposedInPlace(const MatrixType& LU, const int* perm, VectorType& g, double* scratch) {
  const Index n = LU.rows();
  double* s = scratch;
  for (Index i = 0; i < n; ++i) {  // Uᵀ lower: row i of Uᵀ is column i of U
    double sum = g[i];
    for (Index j = 0; j < i; ++j) sum -= LU(j, i) * s[j];
    s[i] = sum / LU(i, i);
  }
  for (Index i = n - 1; i >= 0; --i) {  // Lᵀ unit upper: row i is column i of L
    double sum = s[i];
    for (Index j = i + 1; j < n; ++j) sum -= LU(j, i) * s[j];
    s[i] = sum;
  }
  for (Index i = 0; i < n; ++i) g[perm[i]] = s[i];
}

}  // namespace stance::lcp::internal
