// Independent checks of Phase I and Phase II answers for stance-bench,
// written from the dynamics (docs/contact-qp.md) without the solver's code:
//
//     v_b⁺ = v_b + A⁻¹ (R_b z + h f_b − h B q̈_des),   v_q⁺ = v_q + h q̈_des
//     x(z) = (Bᵀ (v_b⁺ − v_b) + h C q̈_des − R_q z) / h − f_q
//
// Phase I answer: z ≥ 0, friction rows μ c_N − Σ tangential ≥ 0, normal
// velocities Nᵀ v⁺ ≥ 0, x = x(z), v_b_plus = v_b⁺ (each within `tol` of its
// scale), and Σ c_N ≤ κ when Phase I used that row. Phase II answer: the same feasibility, the same
// base impulse R_b z₂ = R_b z₁ (so the same v⁺ and energy), x₂ = x(z₂), ‖x₂‖ ≤ ‖x₁‖. Optimality is
// checked separately, against the reference solvers.
#pragma once

#include <string>

#include "stance/contact/phase2.hpp"

namespace stance::bench {

/// Empty when r1 is a verified, feasible, consistent Phase I answer;
/// otherwise what failed, e.g. "phase1: status solver_failure".
std::string CheckPhase1(const contact::ContactProblem& p, const contact::Phase1Result& r1,
                        double tol);

/// Empty when r2 is a solved (not fallback), feasible Phase II answer that
/// keeps Phase I's base impulse and does not increase the torque norm.
std::string CheckPhase2(const contact::ContactProblem& p, const contact::Phase1Result& r1,
                        const contact::Phase2Result& r2, double tol);

}  // namespace stance::bench
