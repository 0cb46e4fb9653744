// Lemke's algorithm for LCPs whose matrix is a product of thin factors:
//
//     find z (n)  such that  w = U Vᵀ z + q ≥ 0,  z ≥ 0,  zᵀ w = 0,
//     U, V (n × r),  r ≪ n.
//
// Phase I's contact LCP has this form with r ≤ 14 whatever the number of
// contacts (docs/solver.md). The structure bounds every basis: B = [I_W,
// −M_S, −d] (basic slacks W, basic z's S, the artificial z₀ with covering
// vector d) is nonsingular only if its structural columns −M_S and −d number
// at most r + 1, because on the rows where w is nonbasic they are a rank-r
// matrix plus one column. So B⁻¹ is never formed: a solve with B is one LU of
// that (k ≤ r + 1)-square block plus O(n r) work, and a pivot costs
// O(n r + r³) instead of the dense solver's O(n²); the solution has at most
// r nonzero entries.
//
// Same contract as LemkeSolver (lemke.hpp): covering vector, lexicographic
// ratio test (B⁻¹ is read only on the tied rows, one column at a time while
// the tie lasts), scaling and relative tolerances, pivot cap, verification of
// the returned point on the original problem, warm start from a previous
// complementary basis (covering vector B₀·1, the equivalent of the dense
// solver's principal pivot transform), named statuses, no heap allocation
// once the workspace is sized.
#pragma once

#include <cstdint>
#include <vector>

#include "stance/lcp/lemke.hpp"

namespace stance::lcp {

/// Scratch memory for problems of size n ≤ capacity and rank r ≤ max_rank.
/// Sized once; Solve() does not allocate.
class LowRankLcpWorkspace {
 public:
  LowRankLcpWorkspace(Index capacity, Index max_rank);
  Index capacity() const { return capacity_; }
  Index max_rank() const { return max_rank_; }

 private:
  friend class LowRankLemkeSolver;
  friend class LowRankPivoting;
  Index capacity_, max_rank_;
  std::vector<double> u_;       // capacity × max_rank: U / m_scale
  std::vector<double> q_;       // capacity: q / q_scale
  std::vector<double> d_;       // capacity: covering vector
  std::vector<double> b_;       // capacity: w of the returned point, for its check
  std::vector<double> wval_;    // capacity: values of the basic slacks (indexed by row)
  std::vector<double> wdir_;    // capacity: entering direction on the slacks
  std::vector<double> block_;   // (r + 1)²: structural block of B, LU-factored
  std::vector<double> raw_;     // (r + 1)²: the same block, unfactored, kept across pivots
  std::vector<double> cval_;    // r + 1: values of the structural variables
  std::vector<double> cdir_;    // r + 1: entering direction on them
  std::vector<double> small_;   // 4 (r + 1): scratch (3 (r + 1) in the lexicographic test)
  std::vector<double> lex_;     // capacity + r + 1: tied candidates' entries of one column of B⁻¹
  std::vector<int> perm_;       // r + 1: LU row order
  std::vector<int> rows_;       // r + 1: rows whose slack is nonbasic
  std::vector<int> cols_;       // r + 1: structural basic variables
  std::vector<int> row_pos_;    // capacity: position of a row in rows_, or -1
  std::vector<int> ties_;       // capacity + r + 1: candidate slots of the ratio test
  std::vector<int> tie_map_;    // capacity + r + 1: surviving candidates of the lexicographic test
  std::vector<int> lex_columns_;  // capacity + 2 (r + 1): the columns the lexicographic test reads
  std::vector<std::uint8_t> w_basic_;  // capacity
};

/// Lemke's algorithm on w = U Vᵀ z + q. Stateless: all state lives in the
/// workspace.
class LowRankLemkeSolver {
 public:
  /// Solves w = U Vᵀ z + q, z ≥ 0, w ≥ 0, zᵀw = 0.
  ///  U, V (n × r), q (n), z (n, output; zero unless IsSolved(status)).
  ///  basis: optional; in: warm start (used when basis->size == n),
  ///         out: the final complementary basis when solved (else cleared).
  /// Never throws; bad sizes, r above the workspace's rank or non-finite data
  /// give kBadInput.
  static LcpResult Solve(const ConstMatrixRef& U, const ConstMatrixRef& V,
                         const ConstVectorRef& q, const LemkeParameters& params,
                         LowRankLcpWorkspace& workspace, Eigen::Ref<VectorX> z,
                         LcpBasis* basis = nullptr);
};

}  // namespace stance::lcp
