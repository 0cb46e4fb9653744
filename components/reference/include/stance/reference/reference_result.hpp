// What the reference QP solvers (Ipopt, ODE's Dantzig LCP) return, and the
// checks shared by both. The references solve contact::DenseQp
//
//     minimize_x  ½ xᵀ H x + cᵀ x   s.t.  A x ≥ b,  and x ≥ 0 when `nonnegative`,
//
// the explicit form of Phase I and Phase II (qp_form.hpp), so that the
// benchmark can compare them with Lemke on the same problems. They are not for
// the tick: both allocate.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "stance/contact/qp_form.hpp"
#include "stance/core/types.hpp"

namespace stance::reference {

/// How a reference solve ended. Values may be logged: never renumber.
enum class ReferenceStatus : std::uint32_t {
  kSolved = 0,          ///< The solver reports an optimum at its tight tolerances.
  kAcceptable = 1,      ///< Ipopt only: converged to its looser "acceptable" level.
  kInfeasible = 2,      ///< The solver reports the QP (or its dual) infeasible.
  kIterationLimit = 3,  ///< Stopped at the iteration cap.
  kFailed = 4,          ///< Any other failure (numerical trouble, internal error).
  kBadInput = 5,        ///< Sizes disagree or the data are not finite.
};

/// Stable lower-case name, e.g. "iteration_limit".
const char* ToString(ReferenceStatus status);

/// Result of one reference solve.
struct ReferenceResult {
  ReferenceStatus status = ReferenceStatus::kBadInput;
  /// Solution (variables()); empty on kBadInput, the last iterate otherwise.
  VectorX x;
  /// ½ xᵀHx + cᵀx of the QP as given (never of a regularized copy); NaN if no x.
  double objective = std::numeric_limits<double>::quiet_NaN();
  /// Largest violation of A x ≥ b and (if nonnegative) x ≥ 0, in the units of
  /// b and x; +inf if no x.
  double max_violation = std::numeric_limits<double>::infinity();
  /// Wall time of Solve(), including every formulation step [s].
  double seconds = 0.0;
  /// The part of `seconds` spent inside the solver's own call (OptimizeTNLP,
  /// dSolveLCP), without building its input [s].
  double solver_seconds = 0.0;
  /// Ipopt: interior-point iterations. Dantzig: dSolveLCP calls (proximal steps).
  int iterations = 0;
  /// Dantzig: δ added to H's diagonal (0 when H was used as is). Ipopt: 0.
  double regularization = 0.0;
  /// The solver's own word, e.g. "Solve_Succeeded" or "dSolveLCP: true".
  std::string message;
};

/// A reference solver of contact::DenseQp (Ipopt, Dantzig), so that the
/// phases (reference_phases.hpp) can be answered by either.
class QpSolver {
 public:
  virtual ~QpSolver() = default;
  /// Solves qp. Never throws.
  virtual ReferenceResult Solve(const contact::DenseQp& qp) = 0;
};

/// Largest violation of A x ≥ b and (if qp.nonnegative) x ≥ 0; 0 when feasible.
double MaxViolation(const contact::DenseQp& qp, const VectorX& x);

/// Empty when qp is well formed (square H, sizes of c, A, b agree, finite),
/// otherwise a message such as "A: expected 8 columns, got 7".
std::string ValidateQp(const contact::DenseQp& qp);

/// Fills objective and max_violation of `result` from result.x; sets
/// status to kFailed when x is missing or not finite.
void Evaluate(const contact::DenseQp& qp, ReferenceResult& result);

}  // namespace stance::reference
