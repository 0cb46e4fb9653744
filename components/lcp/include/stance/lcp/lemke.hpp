// Lemke's complementary pivoting algorithm for dense linear complementarity
// problems:
//
//     find z (n)  such that  w = M z + q ≥ 0,  z ≥ 0,  zᵀ w = 0.
//
// Properties (see docs/solver.md for the justification of each):
//  - covering vector 1 and one artificial variable z₀;
//  - lexicographic minimum-ratio test (rows of the basis inverse), so it
//    terminates on degenerate problems, which contact LCPs always are;
//  - the problem is scaled to unit max-norm before pivoting, and every
//    tolerance is relative to that scale;
//  - a pivot cap, so exponential (Murty-type) problems stop cleanly;
//  - the returned point is verified on the original (M, q): an unverified
//    point is never reported as solved, and z is zeroed on failure;
//  - a warm start from a previous complementary basis, through a principal
//    pivot transform: when the basis still solves the problem this costs one
//    small factorization and zero pivots;
//  - no heap allocation once the workspace is sized (LcpWorkspace).
//
// Lemke processes every copositive-plus matrix, in particular every positive
// semidefinite one (the contact LCPs here): on those, ray termination proves
// the LCP infeasible. On other matrices ray termination may occur although a
// solution exists; it is reported as such, never hidden.
#pragma once

#include <cstdint>
#include <vector>

#include "stance/core/types.hpp"

namespace stance::lcp {

/// What a solve ended with. Values travel on the bus: never renumber.
enum class LcpStatus : std::uint32_t {
  kSolved = 0,            ///< Verified solution found by pivoting (or warm basis).
  kTrivial = 1,           ///< q ≥ 0: z = 0 solves it (verified).
  kRayTermination = 2,    ///< No blocking variable: no solution (for PSD M: infeasible).
  kPivotCap = 3,          ///< Stopped after LemkeParameters::max_pivots pivots.
  kNumericalFailure = 4,  ///< Singular basis or a point that failed verification.
  kBadInput = 5,          ///< Sizes, non-finite entries, or n above the workspace capacity.
};

/// Stable lower-case name, e.g. "ray_termination".
const char* ToString(LcpStatus status);

/// True for kSolved and kTrivial: the only statuses that come with a usable z.
inline bool IsSolved(LcpStatus s) { return s == LcpStatus::kSolved || s == LcpStatus::kTrivial; }

/// How a warm start went.
enum class WarmStart : std::uint32_t {
  kNone = 0,      ///< No basis given (or of the wrong size): cold start.
  kAccepted = 1,  ///< Pivoting started from the given basis.
  kRejected = 2,  ///< The basis was singular or ill-conditioned: cold start instead.
};
const char* ToString(WarmStart warm_start);

struct LemkeParameters {
  /// Pivot cap; ≤ 0 selects the default 20 n + 100.
  int max_pivots = 0;
  /// A column entry counts as a blocking pivot only above this fraction of
  /// the column's max-norm (on the scaled problem).
  double pivot_tolerance = 1e-9;
  /// Ratios within this relative distance of the minimum are ties and go to
  /// the lexicographic test.
  double tie_tolerance = 1e-11;
  /// Verification bound on ‖min(z, w)‖∞ of the scaled problem, relative to
  /// (1 + ‖z‖∞) in scaled units.
  double verify_tolerance = 1e-9;
  /// Recompute the basis inverse from scratch after this many pivots
  /// (≤ 0: max(n, 25)).
  int refactor_interval = 0;
};

/// A complementary basis: z_basic[i] is 1 when z_i is basic (w_i nonbasic).
/// Filled by every successful solve, taken as the warm start of the next.
struct LcpBasis {
  LcpBasis() = default;
  /// Reserves room for problems up to `capacity`, so solves never allocate.
  explicit LcpBasis(Index capacity) { z_basic.reserve(static_cast<std::size_t>(capacity)); }
  std::vector<std::uint8_t> z_basic;  ///< (size) 0/1 flags.
  Index size = 0;                     ///< n of the problem it came from; 0 = none.
  void Clear() { size = 0; }
};

/// After a cold solve fails numerically (a singular or inaccurate final
/// basis), both Lemke solvers try once more from scratch with
/// tie_tolerance × this: ratios that differ by less than the band are taken
/// as tied, and on degenerate contact LCPs a band that merges rows which are
/// not tied can lead the lexicographic rule into a basis that does not verify
/// (tests/data/contact/crawl_cold_tie_failure.json). Costs one more solve,
/// only on such failures.
inline constexpr double kNarrowTieFactor = 1e-2;

/// Statistics and status of one solve. The solution itself is written into
/// the caller's z (so nothing is allocated).
struct LcpResult {
  LcpStatus status = LcpStatus::kBadInput;
  WarmStart warm_start = WarmStart::kNone;
  bool verified = false;   ///< z passed the check on the original (M, q).
  int pivots = 0;          ///< Pivots performed (the z₀ entry counts as one).
  int refactorizations = 0;
  /// The last resort was taken: a cold solve with the tie band narrowed by
  /// kNarrowTieFactor, after the cold one failed numerically; `status` is its
  /// outcome.
  bool narrowed_ties = false;
  /// ‖min(z, w)‖∞ on the original problem, which is the largest violation of
  /// z ≥ 0, w ≥ 0 and complementarity; +inf when no point was produced.
  double residual = 0.0;
  double seconds = 0.0;    ///< Wall time of the solve [s].
};

/// Scratch memory for problems of size n ≤ capacity. Sized once; Solve() does
/// not allocate.
class LcpWorkspace {
 public:
  explicit LcpWorkspace(Index capacity);
  Index capacity() const { return capacity_; }

 private:
  friend class LemkeSolver;
  Index capacity_;
  std::vector<double> mw_;     // capacity²: working (scaled, transformed) M
  std::vector<double> qw_;     // capacity: working q
  std::vector<double> binv_;   // capacity²: basis inverse
  std::vector<double> lu_;     // capacity²: factorization scratch
  std::vector<double> xb_;     // capacity: basic variable values
  std::vector<double> col_;    // capacity: entering column B⁻¹ a
  std::vector<double> tmp_;    // 2 capacity: scratch
  std::vector<double> aux_;    // capacity²: scratch of the warm-start transform
  std::vector<int> basis_;     // capacity: variable in each row
  std::vector<int> position_;  // 2 capacity + 1: row of each variable or -1
  std::vector<int> perm_;      // capacity: pivot order of the LU
  std::vector<int> order_;     // capacity: variable order of the warm-start transform
  std::vector<int> ties_;      // capacity: candidate rows of the ratio test
  std::vector<std::uint8_t> swapped_;  // capacity: roles of w_i and z_i swapped by the warm start
};

/// Lemke's algorithm. Stateless: all state lives in the workspace, so one
/// solver object may serve many workspaces.
class LemkeSolver {
 public:
  /// Solves w = M z + q, z ≥ 0, w ≥ 0, zᵀw = 0.
  ///  M (n × n), q (n), z (n, output; zero unless IsSolved(status)).
  ///  basis: optional; in: warm start (used when basis->size == n),
  ///         out: the final complementary basis when solved (else cleared).
  /// Never throws; bad sizes or non-finite data give kBadInput.
  static LcpResult Solve(const ConstMatrixRef& M, const ConstVectorRef& q,
                         const LemkeParameters& params, LcpWorkspace& workspace,
                         Eigen::Ref<VectorX> z, LcpBasis* basis = nullptr);
};

/// ‖min(z, Mz + q)‖∞: the largest violation of the three LCP conditions.
double LcpResidual(const ConstMatrixRef& M, const ConstVectorRef& q, const ConstVectorRef& z);

}  // namespace stance::lcp
