// ODE's Dantzig LCP solver (dart::external::ode::dSolveLCP, Debian
// libdart-external-odelcpsolver-dev) as an independent reference, solving a
// contact::DenseQp through its dual.
//
// dSolveLCP solves  A λ = b + w  with, for lo = 0, hi = +∞ per entry,
// λ ≥ 0, w ≥ 0, λᵀw = 0, by principal pivoting on an LDLᵀ of the clamped
// block: it needs A symmetric positive (semi)definite. With all constraints
// stacked as Ā x ≥ b̄ (Ā = [A; I], b̄ = [b; 0] when x ≥ 0), the KKT conditions
// of the QP with H positive definite are exactly
//
//     x = H⁻¹ (Āᵀ λ − c),   w = Ā H⁻¹ Āᵀ λ − (b̄ + Ā H⁻¹ c) ≥ 0,   λ ≥ 0,  λᵀw = 0,
//
// i.e. that LCP with A_ode = Ā H⁻¹ Āᵀ (PSD) and b_ode = b̄ + Ā H⁻¹ c.
// Two documented regularizations make it well posed:
//  - H singular (Phase I: G has rank ≤ 6): a proximal-point method. Each
//    step solves min ½xᵀHx + cᵀx + ½δ‖x − x_k‖² (x_0 = 0, δ =
//    hessian_regularization · max H_ii), i.e. the dual above with H + δI and
//    c − δ x_k. The first step is the classical "H + δI" regularization (the
//    minimum-norm point of the optimal set up to O(δ)); each further step
//    shrinks the O(δ) objective bias (proximal point converges to an exact
//    minimizer of the original QP). proximal_iterations steps follow the first.
//  - A_ode has rank ≤ m < rows (Ā has more rows than columns), so a clamped
//    block may be singular: A_ode is Jacobi-scaled to unit diagonal and ODE's
//    "constraint force mixing" ε = dual_regularization is added to that
//    diagonal. This softens active row i by about ε λ_i (scaled), which the
//    reported max_violation shows; the size of the effect grows like ε/δ,
//    so ε starts tiny and is raised only when a solve fails (see below).
// x is recovered from λ and always evaluated on the original QP (objective
// with the original H). ODE's fatal asserts (dDebug/dError, which would
// abort) become a kFailed result instead.
#pragma once

#include <vector>

#include "stance/reference/reference_result.hpp"

namespace stance::reference {

struct DantzigParameters {
  /// δ relative to max H_ii, used only when H is singular (see below).
  double hessian_regularization = 1e-4;
  /// Proximal steps after the first when H is singular.
  int proximal_iterations = 3;
  /// H counts as singular when the smallest Cholesky pivot squared is below
  /// this fraction of max H_ii (or the factorization fails).
  double singular_ratio = 1e-12;
  /// ε added to the unit diagonal of the Jacobi-scaled A_ode (first try).
  double dual_regularization = 1e-14;
  /// ε is multiplied by 100 and the solve repeated, up to this value, while
  /// dSolveLCP fails or the answer violates the constraints by more than
  /// accept_violation · max(‖b‖∞, ‖x‖∞); the least-violating answer is returned.
  double max_dual_regularization = 1e-8;
  double accept_violation = 1e-8;
};

/// Dantzig through the dual. Keeps its buffers between solves.
class DantzigQpSolver final : public QpSolver {
 public:
  explicit DantzigQpSolver(const DantzigParameters& params = {});

  /// Solves qp. Never throws. kSolved when dSolveLCP returns true and the
  /// recovered x is finite; kFailed otherwise (x is still reported).
  ReferenceResult Solve(const contact::DenseQp& qp) override;

 private:
  struct OdeLcp;
  /// One attempt at constraint force mixing `eps` (on A_ode's unit
  /// diagonal): the proximal steps, each one dSolveLCP call, x (m) out.
  /// False, with `message` saying why, when a call fails or ODE complains;
  /// else whether x is finite. Counts its calls and their time in `result`.
  bool SolveAtCfm(const OdeLcp& lcp, double eps, VectorX& x, std::string& message,
                  ReferenceResult& result);

  DantzigParameters params_;
  std::vector<double> a_, lambda_, b_, w_, lo_, hi_;  // ODE's padded row-major buffers
};

/// Routes ODE's non-fatal messages (e.g. "LCP internal error, s <= 0"),
/// which it would print to stderr, to a counter; returns the count so far.
/// ODE's fatal error and debug handlers are left alone. Called by the solver.
long OdeMessageCount();

}  // namespace stance::reference
