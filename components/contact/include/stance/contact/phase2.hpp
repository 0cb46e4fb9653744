// Phase II: inside the optimal set of Phase I, the contact impulses that need
// the least joint torque (paper eqs. 14–20).
//
// The optimal set of Phase I is z* + null(R_b) ∩ {z ≥ 0, friction}: moving along
// null(R_b) changes neither v⁺ nor the dissipated energy. Along it the torques
// are affine, x(z) = x* − R_q (z − z*) / h, and Phase II is
//
//     minimize  ½ ‖x(z)‖² + tie-break   s.t.  z in the optimal set.
//
// Two methods solve it (Phase2Parameters::method); both verify their answer
// before reporting it solved, fall back to Phase I's answer otherwise, and
// allocate nothing per tick.
//
// kNewton (default): the generator form and its dual, exact and O(n) per
// iteration. The impulse of contact i is a nonnegative combination β ≥ 0 of
// the four edges n̂ ± μŝ, n̂ ± μt̂ of its friction pyramid (the same edges as
// Phase I's factored LCP, the same cone as the design note's friction row),
// so the optimal set is {β ≥ 0 : Γ β = b} with Γ (6 × 4n) the edges' base
// wrenches and b = R_b z*. With Y (nq × 4n) the edges' joint torques / h and
// a = x* + R_q z* / h, so that x = a − Y β:
//
//     minimize_β  ½ ‖a − Y β‖² + ½ ε ‖β‖²   s.t.  β ≥ 0,  Γ β = b,
//
// ε = regularization · ‖Y‖_F². Strictly convex: one optimum, continuous in
// the data. Its dual is an unconstrained concave maximization over
// θ = (y, ν) ∈ R^(nq+6) — the torque residual and the base-wrench multiplier —
// with β(θ) = max(0, Γᵀν − Yᵀy) / ε in closed form:
//
//     maximize_θ  −½ ‖y‖² − aᵀy + bᵀν − ‖max(0, Γᵀν − Yᵀy)‖² / (2ε),
//
// piecewise quadratic with a piecewise-linear gradient. Semismooth Newton
// (generalized Hessian over the active edges, exact line search over the
// kinks of the piecewise-linear directional derivative) identifies the active edges and
// then lands on the optimum exactly; every iteration costs O(n (nq+6)²). The
// warm start is the previous tick's set of active edges (completed, when it
// does not span the base wrench, with the edges that were nearest to turning
// on): the first step goes straight to the optimum of that piece, which is
// the answer when the set has not changed. Solved means: the dual gradient
// (= the primal residuals: y − (Yβ − a) and Γβ − b) vanished to
// newton_tolerance, and the recovered z verifies.
//
// kLemke: the design note's form and Lemke's algorithm. With P an orthonormal
// basis of null(R_b) from the SVD of R_b and W = R_q P / h:
//
//     minimize_w  ½ ‖x* − W w‖² + ½ ε ‖z* + P w‖²
//     s.t.        z* + P w ≥ 0,   friction rows on z* + P w,
//
// ε = regularization · ‖R_q / h‖_F², solved in z rather than w: the same QP,
// with z* + P w written as z ≥ 0 plus E (z − z*) = 0, where the rows of E
// (r = rank R_b) are the orthonormal row-space basis from the same SVD. Its
// KKT LCP has blocks of order one (WᵀW, not the ill-conditioned (WᵀW + εI)⁻¹
// of the dual in w: docs/solver.md, "Phase II", compares the forms), and it
// needs the r ≤ 6 row-space vectors instead of the 5n − r nullspace ones. The equality is eliminated: Gauss–Jordan with complete
// pivoting on E picks r dependent impulses z_B = c − F z_N, so the LCP (6n
// rows, dense) is in z_N ≥ 0 with z_B ≥ 0 and friction as rows.
//
// The two methods differ only in the tie-break among torque-optimal
// distributions (ε‖β‖² or ε‖z‖², both of relative weight `regularization`):
// their torques agree to O(regularization) (tests/contact/phase2_test.cpp).
//
// Failure policy: when Phase II fails, the result carries Phase I's z and x
// with status kFallback and the reason in lcp/failure; it never returns zero
// or NaN torques.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "stance/contact/phase1.hpp"
#include "stance/core/arena.hpp"

namespace stance::contact {

enum class Phase2Method : std::uint32_t {
  kNewton = 0,  ///< Semismooth Newton on the dual of the generator form (default).
  kLemke = 1,   ///< Lemke's algorithm on the design note's LCP (6n rows, dense).
};
const char* ToString(Phase2Method method);
/// Every method by its ToString() name (for command-line options).
const std::map<std::string, Phase2Method>& Phase2MethodNames();

struct Phase2Parameters {
  Phase2Method method = Phase2Method::kNewton;
  lcp::LemkeParameters lemke;  ///< kLemke only.
  /// kNewton: iteration cap (reported as LcpStatus::kPivotCap when reached).
  int max_newton_iterations = 60;
  /// kNewton: converged when the dual gradient's largest entry (scaled
  /// torque and base-wrench residuals) is below this, relative to the data.
  double newton_tolerance = 1e-10;
  /// Tie-breaking weight relative to ‖Y‖_F² (kNewton) or ‖R_q / h‖_F²
  /// (kLemke) (dimensionless).
  double regularization = 1e-5;
  /// Singular values of R_b below this fraction of the largest count as zero.
  double rank_tolerance = 1e-9;
  bool warm_start = true;
  /// Feasibility tolerance of the final check, relative to the impulse scale.
  double verify_tolerance = 1e-7;
};

struct Phase2Result {
  /// kSolved, or kFallback (with `failure` saying why), or kBadInput when the
  /// Phase I solution given was not a solved one.
  PhaseStatus status = PhaseStatus::kBadInput;
  /// When status == kFallback: what went wrong (kSolverFailure, kVerifyFailure, ...).
  PhaseStatus failure = PhaseStatus::kSolved;
  Phase2Method method = Phase2Method::kNewton;
  /// The solver's report. kLemke: the LCP's. kNewton: status kSolved,
  /// kPivotCap (iteration cap) or kNumericalFailure; `pivots` counts Newton
  /// iterations; `residual` is the final dual gradient (scaled).
  lcp::LcpResult lcp;
  VectorX beta;                   ///< kNewton: (4n) friction-pyramid edge weights [N·s]; else empty.
  VectorX z;                      ///< (5n) contact impulses [N·s].
  VectorX x;                      ///< (nq) joint torques [N·m].
  Index nullspace_dim = 0;        ///< dim null(R_b) = 5n − rank(R_b).
  double torque_norm_phase1 = 0;  ///< ‖x*‖ [N·m].
  double torque_norm = 0;         ///< ‖x‖ [N·m]; ≤ ‖x*‖ up to the ε term.
  double objective = 0;           ///< ½‖x‖² + ½ε‖β‖² (kNewton) or ½‖x‖² + ½ε‖z‖² (kLemke).
  double max_violation = 0;       ///< Largest violation of z ≥ 0 and friction [N·s].
  double seconds = 0;             ///< Wall time of the whole phase [s].
};

class Phase2Workspace {
 public:
  Phase2Workspace(Index max_nv, Index max_contacts);
  Index max_nv() const { return max_nv_; }
  Index max_contacts() const { return max_contacts_; }
  void ResetWarmStart() {
    basis_.Clear();
    previous_rank_ = -1;
    dual_size_ = -1;
  }

 private:
  friend class Phase2Solver;
  Index max_nv_, max_contacts_;
  lcp::LcpWorkspace lcp_;
  lcp::LcpBasis basis_;
  std::vector<int> columns_;          // dependent, then independent impulse indices
  std::vector<std::uint8_t> taken_;   // per impulse: chosen as dependent
  int previous_dependent_[6] = {};    // last tick's dependent impulses
  Index previous_rank_ = -1, previous_impulses_ = -1;
  // kNewton's warm start: k_j = (Γᵀν − Yᵀy)_j of each edge at the last
  // optimum (≥ 0: active), for a dual of size dual_size_ = nq + 6 over
  // dual_edges_ = 4n edges.
  std::vector<double> edge_score_;
  Index dual_size_ = -1, dual_edges_ = -1;
  Arena arena_;
};

class Phase2Solver {
 public:
  /// Smooths `phase1` (a result of Phase1Solver on the same problem).
  static void Solve(const ContactProblem& problem, const Phase1Result& phase1,
                    const Phase2Parameters& params, Phase2Workspace& workspace,
                    Phase2Result& result);

 private:
  // Each fills result.z, x, lcp, beta, objective and *objective_star (the
  // same objective at Phase I's own point) and returns kSolved or the reason
  // of failure; Solve() verifies.
  static PhaseStatus SolveByNewton(const ContactProblem& problem, const Phase1Result& phase1,
                                   const Phase2Parameters& params, Phase2Workspace& workspace,
                                   Phase2Result& result, double* objective_star);
  static PhaseStatus SolveByLemke(const ContactProblem& problem, const Phase1Result& phase1,
                                  const Phase2Parameters& params, Phase2Workspace& workspace,
                                  Phase2Result& result, double* objective_star);
};

}  // namespace stance::contact
