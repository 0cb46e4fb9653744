// Phase I: the maximum-dissipation contact QP (paper eqs. 1–13), solved as an
// LCP by Lemke's algorithm.
//
//     minimize_z  ½ zᵀ G z + cᵀ z
//     G = R_bᵀ A⁻¹ R_b (5n × 5n, PSD, rank ≤ 6),  c = R_bᵀ (p + A⁻¹ B v_q⁺)
//     s.t.  z ≥ 0
//           μ_i c_N,i − (c_S⁺,i + c_S⁻,i + c_T⁺,i + c_T⁻,i) ≥ 0     (friction, n)
//           N_bᵀ (Z z + p) + N_qᵀ v_q⁺ ≥ 0                          (no penetration, n)
//
// with A, B the base blocks of M, Z = A⁻¹ R_b and p = v_b + A⁻¹ h (f_b − B q̈_des).
// Only the 6 × 6 base block is factorized; M⁻¹ is never formed.
//
// Two objectives (Phase1Parameters::objective), one QP structure: only c differs.
//  - kPaper: the kinetic energy after the step, ½ v⁺ᵀ M v⁺, with the joint
//    velocities prescribed: c = R_bᵀ (p + A⁻¹ B v_q⁺). Friction brakes the
//    base's momentum, so a commanded base motion is predicted as feet sliding
//    under a still base (docs/stand-config.md, "Results").
//  - kTracking (default): the kinetic-energy metric of the deviation from the
//    desired motion, ½ ‖v⁺ − v_des⁺‖²_M with v_des⁺ = [v_b,des⁺; v_q⁺]:
//    c = R_bᵀ (p − v_b,des⁺), v_b,des⁺ = ContactProblem::base_velocity_des.
//    The paper's objective is the special case v_b,des⁺ = −A⁻¹ B v_q⁺, and a
//    problem without a base target is solved with it. Friction stays in the
//    cone and contact unilateral, so a motion the cone cannot deliver is still
//    predicted as slipping. docs/contact-qp.md, "Tracking form", derives it.
//
// The paper's optional row 1ᵀc_N ≤ κ, with κ the total normal impulse of the
// frictionless problem, is used by default with the paper's objective
// (Phase1Parameters::limit_normal_impulse): without it, a sliding contact lets
// the QP buy extra friction with extra normal impulse, which no physical
// contact does (docs/solver.md, "Phase I", has the measurement). The
// frictionless problem is one more LCP of 2n rows. With a base target the row
// is never added: the target already prices the normal impulse, and the
// frictionless optimum's total is no bound on what a tracked motion needs
// (docs/contact-qp.md, "Tracking form").
//
// The torques follow from the joint rows of the dynamics:
//
//     x(z) = (Bᵀ (v_b⁺ − v_b) + h C q̈_des − R_q z) / h − f_q        (nq) [N·m]
//
// x is the whole joint actuation (inverse-dynamics torque included).
//
// Two LCP forms of the same QP (Phase1Parameters::lcp_form):
//  - kFactored (default): the impulses as non-negative weights β (4n) of the
//    friction pyramid's edges n̂ ± μŝ, n̂ ± μt̂, so the cone is β ≥ 0 and the
//    friction rows disappear. The whole KKT matrix is then U Vᵀ of rank ≤ 14
//    (the base wrench and the no-penetration rows go through the 6-D base
//    block, plus the κ row), solved by lcp::LowRankLemkeSolver in O(n) per
//    pivot. z is recovered with opposite components netted (at most one of
//    c_S⁺, c_S⁻ nonzero, likewise T). LCP size 5n + 1.
//  - kDense: the design note's LCP as written (7n + 1 rows), dense Lemke.
// Both reach the same optimum (the objective depends on z only through the
// base wrench R_b z, which is unique); the impulse distribution may differ,
// which is Phase II's business.
#pragma once

#include <Eigen/Cholesky>
#include <cstdint>
#include <map>
#include <string>

#include "stance/contact/contact_problem.hpp"
#include "stance/contact/phase_status.hpp"
#include "stance/core/arena.hpp"
#include "stance/lcp/lemke.hpp"
#include "stance/lcp/low_rank_lemke.hpp"

namespace stance::contact {

/// Which LCP form of Phase I is solved (see the top of this file).
enum class Phase1LcpForm : std::uint32_t {
  kFactored = 0,  ///< Pyramid generators, M = U Vᵀ (rank ≤ 14), low-rank Lemke.
  kDense = 1,     ///< The design note's 7n + 1 rows, dense Lemke.
};
const char* ToString(Phase1LcpForm form);
/// Every form by its ToString() name (for command-line options).
const std::map<std::string, Phase1LcpForm>& Phase1LcpFormNames();

/// What Phase I minimizes (see the top of this file). Values travel in
/// configs by name: never rename.
enum class Phase1Objective : std::uint32_t {
  kTracking = 0,  ///< ½‖v⁺ − v_des⁺‖²_M: realizes ContactProblem::base_velocity_des.
  kPaper = 1,     ///< ½ v⁺ᵀ M v⁺: the paper's kinetic energy (brakes the base).
};
const char* ToString(Phase1Objective objective);
/// Every objective by its ToString() name (for command-line options).
const std::map<std::string, Phase1Objective>& Phase1ObjectiveNames();

/// True when Phase I with `objective` tracks the problem's base target, i.e.
/// c = R_bᵀ (p − v_b,des⁺) (and no κ row is added).
bool TracksBaseTarget(const ContactProblem& problem, Phase1Objective objective);

struct Phase1Parameters {
  lcp::LemkeParameters lemke;
  Phase1Objective objective = Phase1Objective::kTracking;
  Phase1LcpForm lcp_form = Phase1LcpForm::kFactored;
  /// Reuse the previous tick's LCP basis (kept in the workspace).
  bool warm_start = true;
  /// When the factored LCP fails (numerical failure, pivot cap), solve the
  /// same QP in the dense form in the same tick (Phase1Result::lcp_form says
  /// which form answered).
  bool dense_fallback = true;
  /// Add the row 1ᵀc_N ≤ κ (κ from the frictionless problem) when the base
  /// target is not tracked, see above.
  bool limit_normal_impulse = true;
  /// Feasibility tolerance of the final check, relative to the problem's
  /// velocity scale (for no penetration) and impulse scale (friction).
  double verify_tolerance = 1e-7;
};

/// Solution of one Phase I solve. Sizes: z (5n), x (nq), v_b_plus (6).
struct Phase1Result {
  PhaseStatus status = PhaseStatus::kBadInput;
  lcp::LcpResult lcp;     ///< Status, pivots, residual of the Lemke solve (pivots of both
                          ///< forms after a fallback).
  /// The form whose solve is in `lcp`: the parameters' form, or kDense after
  /// the factored form failed with `factored_failure`.
  Phase1LcpForm lcp_form = Phase1LcpForm::kFactored;
  lcp::LcpStatus factored_failure = lcp::LcpStatus::kSolved;
  /// The frictionless solve that gives κ (when limit_normal_impulse).
  lcp::LcpResult frictionless;
  double kappa = 0.0;     ///< κ: bound on the total normal impulse [N·s] (0 when unused).
  VectorX z;              ///< Contact impulses [N·s] (ordering: contact_problem.hpp).
  VectorX x;              ///< Joint torques [N·m]; zero unless status == kSolved.
  Vector6 v_b_plus;       ///< Base velocity after the step [m/s, rad/s].
  /// ½ zᵀGz + cᵀz: the objective (kinetic energy after the step, or of the
  /// deviation from the desired motion) up to a constant [J].
  double objective = 0.0;
  double max_violation = 0.0;  ///< Largest violation of the QP's constraints.
  double seconds = 0.0;   ///< Wall time of the whole phase (assembly + solve) [s].
};

/// Scratch memory for problems with nv ≤ max_nv and n ≤ max_contacts, plus the
/// warm-start basis carried from tick to tick.
class Phase1Workspace {
 public:
  Phase1Workspace(Index max_nv, Index max_contacts);
  Index max_nv() const { return max_nv_; }
  Index max_contacts() const { return max_contacts_; }
  /// Forget the warm-start basis (e.g. after the contact set changed).
  void ResetWarmStart() {
    basis_.Clear();
    frictionless_basis_.Clear();
    factored_basis_.Clear();
    factored_frictionless_basis_.Clear();
  }

 private:
  friend class Phase1Solver;
  Index max_nv_, max_contacts_;
  lcp::LcpWorkspace lcp_;
  lcp::LcpBasis basis_;
  lcp::LcpBasis frictionless_basis_;
  lcp::LowRankLcpWorkspace factored_lcp_;
  lcp::LcpBasis factored_basis_;
  lcp::LcpBasis factored_frictionless_basis_;
  Arena arena_;
};

class Phase1Solver {
 public:
  /// Solves Phase I for `problem` into `result` (whose vectors are resized
  /// only when the contact count changes). Never throws.
  static void Solve(const ContactProblem& problem, const Phase1Parameters& params,
                    Phase1Workspace& workspace, Phase1Result& result);

 private:
  /// The design note's dense LCP of the same QP (Phase1LcpForm::kDense, and
  /// the factored form's fallback): z into result.z, the base wrench R_b z
  /// into xi. False when an LCP failed (result.lcp or result.frictionless
  /// says why). `u`: c = R_bᵀu; `nonpen_offset`: the normal velocities at z =
  /// 0 (n); `size`: 7n, or 7n + 1 with the κ row.
  static bool SolveDense(const ContactProblem& problem, const Phase1Parameters& params,
                         const Eigen::LLT<Matrix6>& llt, const Vector6& u,
                         const VectorMap& nonpen_offset, Index size, Phase1Workspace& ws,
                         Phase1Result& result, Vector6& xi);
  /// The factored LCP of the same QP (Phase1LcpForm::kFactored), over the
  /// edge weights β (4n) and the no-penetration multipliers (n), with the κ
  /// row when `size` is 7n + 1: z into result.z, R_b z into xi. `N`: the
  /// contact normals (nv × n); `llt`, `u`, `nonpen_offset`, `size` as for
  /// SolveDense. Returns kSolved; kSolverFailure when an LCP failed with no
  /// dense fallback; or kFallback when the dense form is to solve it
  /// instead (result.lcp_form and result.factored_failure say so).
  static PhaseStatus SolveFactored(const ContactProblem& problem, const Phase1Parameters& params,
                                   const Eigen::LLT<Matrix6>& llt, const Vector6& u,
                                   const Eigen::Map<const MatrixX>& N,
                                   const VectorMap& nonpen_offset, Index size, Phase1Workspace& ws,
                                   Phase1Result& result, Vector6& xi);
};

}  // namespace stance::contact
