// The two phases written out as explicit dense QPs, for reference solvers
// (Ipopt, ODE's Dantzig), tests and benchmarks. Not for the tick: these
// allocate and form every matrix.
//
//     minimize_x  ½ xᵀ H x + cᵀ x   s.t.  A x ≥ b,  and x ≥ 0 when `nonnegative`.
#pragma once

#include "stance/contact/contact_problem.hpp"
#include "stance/contact/phase2.hpp"

namespace stance::contact {

struct DenseQp {
  MatrixX H;  ///< (m × m) symmetric PSD
  VectorX c;  ///< (m)
  MatrixX A;  ///< (k × m)
  VectorX b;  ///< (k)
  bool nonnegative = true;

  Index variables() const { return H.rows(); }
  double Objective(const VectorX& x) const { return 0.5 * x.dot(H * x) + c.dot(x); }
  /// Largest violation of A x ≥ b and (if nonnegative) x ≥ 0; 0 when feasible.
  double MaxViolation(const VectorX& x) const;
};

/// Phase I in z (5n variables, z ≥ 0; rows: n friction, n no-penetration,
/// then, when kappa ≥ 0, the row κ − 1ᵀc_N ≥ 0 — pass Phase1Result::kappa to
/// get the QP Phase1Solver solved with limit_normal_impulse). `objective`
/// picks c as Phase1Solver does (phase1.hpp).
/// Throws std::invalid_argument when Validate(problem) fails or A is not PD.
DenseQp BuildPhase1Qp(const ContactProblem& problem, double kappa = -1.0,
                      Phase1Objective objective = Phase1Objective::kTracking);

/// For contact impulses z (5n) of Phase I's QP, whoever solved it: the joint
/// torques x(z) (nq) and the base velocity after the step v_b⁺ (6), by the
/// formulas of docs/contact-qp.md that Phase1Solver uses for its own z. So a
/// reference solver's Phase I answer becomes a Phase1Result. Throws
/// std::invalid_argument when Validate(problem) fails or z has the wrong size.
void TorquesFromImpulses(const ContactProblem& problem, const VectorX& z, VectorX& x,
                         Vector6& v_b_plus);

/// Phase II in w (free, dim null(R_b)) around Phase I's impulses z_star (5n)
/// and torques x_star (nq), exactly as Phase2Solver forms it (same P, same ε),
/// without the constant term: objective = ½‖x* − Ww‖² + ½ε‖z* + Pw‖² − const.
/// Rows: 5n of z* + P w ≥ 0, then n friction rows. P (5n × dim) is returned
/// through `nullspace` when non-null so that z = z* + P w can be recovered.
DenseQp BuildPhase2Qp(const ContactProblem& problem, const VectorX& z_star, const VectorX& x_star,
                      const Phase2Parameters& params, MatrixX* nullspace = nullptr);

/// Phase II in the generator form of Phase2Method::kNewton: variables β ≥ 0
/// (4n friction-pyramid edge weights, edge k of contact i at k n + i),
/// objective ½‖a − Yβ‖² + ½ε‖β‖² − ½‖a‖² with a = x* + R_q z*/h, Y the edges'
/// joint torques / h and ε = regularization · ‖Y‖_F²; rows Γβ ≥ b and
/// −Γβ ≥ −b (the equality Γβ = b = R_b z*, 12 rows).
DenseQp BuildPhase2EdgeQp(const ContactProblem& problem, const VectorX& z_star,
                          const VectorX& x_star, const Phase2Parameters& params);

}  // namespace stance::contact
