// Phase II: inside the optimal set of Phase I, the contact impulses that need
// the least joint torque (paper eqs. 14–20).
//
// The optimal set of Phase I is z* + null(R_b) ∩ {z ≥ 0, friction}: moving along
// null(R_b) changes neither v⁺ nor the dissipated energy. With P an orthonormal
// basis of null(R_b) from the SVD of R_b and W = R_q P / h (so that
// x(z* + P w) = x* − W w):
//
//     minimize_w  ½ ‖x* − W w‖² + ½ ε ‖z* + P w‖²
//     s.t.        z* + P w ≥ 0,   friction rows on z* + P w.
//
// The ε term breaks the ties that the torque leaves open (opposite friction
// components growing together; contacts on one rigid foot) by picking the
// smallest impulses, so the optimum is unique: equal inputs give equal
// outputs, nearby inputs nearby outputs. ε = regularization · ‖R_q / h‖_F².
//
// The solver works in z rather than w: the same QP, with z* + P w written as
// z ≥ 0 plus E (z − z*) = 0, where the rows of E (r = rank R_b) are the
// orthonormal row-space basis from the same SVD. Its KKT LCP has blocks of
// order one (WᵀW, not (WᵀW + εI)⁻¹, whose condition number 1/ε made the dual
// LCP in w fail numerically on 40 % of random problems), and it needs the
// r ≤ 6 row-space vectors instead of the 5n − r nullspace ones. The equality
// is eliminated: Gauss–Jordan with complete pivoting on E picks r dependent
// impulses z_B = c − F z_N, so the LCP (6n rows) is in z_N ≥ 0 with z_B ≥ 0
// and friction as rows. (Writing it as E z ≥ E z* and −E z ≥ −E z* instead
// gave 6n + 12 rows and 9 % numerical failures on random problems.)
//
// Failure policy: when Phase II fails, the result carries Phase I's z and x
// with status kFallback and the reason in lcp/failure; it never returns zero
// or NaN torques.
#pragma once

#include "stance/contact/phase1.hpp"
#include "stance/core/arena.hpp"

namespace stance::contact {

struct Phase2Parameters {
  lcp::LemkeParameters lemke;
  /// Tie-breaking weight relative to ‖R_q / h‖_F² (dimensionless).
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
  lcp::LcpResult lcp;
  VectorX z;                      ///< (5n) contact impulses [N·s].
  VectorX x;                      ///< (nq) joint torques [N·m].
  Index nullspace_dim = 0;        ///< dim null(R_b) = 5n − rank(R_b).
  double torque_norm_phase1 = 0;  ///< ‖x*‖ [N·m].
  double torque_norm = 0;         ///< ‖x‖ [N·m]; ≤ ‖x*‖ up to the ε term.
  double objective = 0;           ///< ½‖x‖² + ½ε‖z‖².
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
  Arena arena_;
};

class Phase2Solver {
 public:
  /// Smooths `phase1` (a result of Phase1Solver on the same problem).
  static void Solve(const ContactProblem& problem, const Phase1Result& phase1,
                    const Phase2Parameters& params, Phase2Workspace& workspace,
                    Phase2Result& result);
};

}  // namespace stance::contact
