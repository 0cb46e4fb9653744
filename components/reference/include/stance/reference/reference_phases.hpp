// Phase I and Phase II answered by a reference QP solver (Ipopt, ODE's
// Dantzig) instead of Lemke and Newton: the explicit QPs of qp_form.hpp are
// solved, checked the way the phases check their own answers, and returned as
// a Phase1Result / Phase2Result, so that a stage (stance-phase1 --solver), the
// closed loop (stance-paper) or a benchmark can swap the solver and nothing
// downstream changes. They allocate: for comparison, not for the tick.
#pragma once

#include "stance/contact/contact_problem.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/reference/reference_result.hpp"

namespace stance::reference {

/// Phase I by `solver` on BuildPhase1Qp(problem) without the κ row (no
/// frictionless solve comes first), so with the paper's objective and
/// limit_normal_impulse it is the QP Lemke solves with --no-normal-limit.
/// kSolved when the solver reports an optimum (or Ipopt's acceptable level)
/// and the QP's constraints hold within params.verify_tolerance of the
/// problem's scale; then x and v_b_plus follow from z by TorquesFromImpulses.
/// Otherwise kSolverFailure (kBadInput for a malformed problem) with x = 0.
/// result.lcp.pivots holds the solver's iterations. Never throws.
void SolvePhase1(QpSolver& solver, const contact::ContactProblem& problem,
                 const contact::Phase1Parameters& params, contact::Phase1Result& result);

/// Phase II by `solver` on BuildPhase2Qp (the nullspace form, same P and ε
/// as Phase2Solver): z = z* + P w, x from z by TorquesFromImpulses. kSolved
/// when the solver reports an optimum and z ≥ 0 and friction hold within
/// params.verify_tolerance of the impulse scale; otherwise kFallback with
/// Phase I's z and x (failure says why), as Phase2Solver does; kBadInput when
/// `phase1` is not a solved Phase I result. result.method is
/// params.method (not meaningful here); objective is ½‖x‖². Never throws.
void SolvePhase2(QpSolver& solver, const contact::ContactProblem& problem,
                 const contact::Phase1Result& phase1, const contact::Phase2Parameters& params,
                 contact::Phase2Result& result);

}  // namespace stance::reference
