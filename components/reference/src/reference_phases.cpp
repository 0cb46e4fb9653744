#include "stance/reference/reference_phases.hpp"

#include <algorithm>
#include <stdexcept>

#include "stance/contact/qp_form.hpp"
#include "stance/core/clock.hpp"

namespace stance::reference {
namespace {

bool Converged(ReferenceStatus status) {
  return status == ReferenceStatus::kSolved || status == ReferenceStatus::kAcceptable;
}

double MaxAbs(const VectorX& v) { return v.size() > 0 ? v.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

void SolvePhase1(QpSolver& solver, const contact::ContactProblem& problem,
                 const contact::Phase1Parameters& params, contact::Phase1Result& result) {
  const Stopwatch watch;
  result.lcp = {};
  result.frictionless = {};
  result.lcp_form = params.lcp_form;
  result.factored_failure = lcp::LcpStatus::kSolved;
  result.kappa = 0.0;
  result.v_b_plus.setZero();
  try {
    const contact::DenseQp qp = contact::BuildPhase1Qp(problem, -1.0, params.objective);
    const ReferenceResult r = solver.Solve(qp);
    result.lcp.pivots = r.iterations;
    // The same scale Phase1Solver checks against: impulses and velocities.
    const double scale = 1.0 + MaxAbs(r.x) + MaxAbs(problem.v);
    result.max_violation = r.max_violation;
    if (Converged(r.status) && r.max_violation <= params.verify_tolerance * scale) {
      result.z = r.x;
      contact::TorquesFromImpulses(problem, result.z, result.x, result.v_b_plus);
      result.objective = r.objective;
      result.lcp.status = lcp::LcpStatus::kSolved;
      result.status = contact::PhaseStatus::kSolved;
    } else {
      result.z = r.x.size() == 5 * problem.contacts() ? r.x : VectorX::Zero(5 * problem.contacts());
      result.x.setZero(problem.nq());
      result.lcp.status = lcp::LcpStatus::kNumericalFailure;
      result.status = contact::PhaseStatus::kSolverFailure;
    }
  } catch (const std::invalid_argument&) {
    result.z.setZero(5 * problem.contacts());
    result.x.setZero(problem.nq());
    result.lcp.status = lcp::LcpStatus::kBadInput;
    result.status = contact::PhaseStatus::kBadInput;
  }
  result.seconds = watch.Seconds();
}

void SolvePhase2(QpSolver& solver, const contact::ContactProblem& problem,
                 const contact::Phase1Result& phase1, const contact::Phase2Parameters& params,
                 contact::Phase2Result& result) {
  const Stopwatch watch;
  result.method = params.method;
  result.failure = contact::PhaseStatus::kSolved;
  result.lcp = {};
  result.beta.resize(0);
  result.nullspace_dim = 0;
  if (phase1.status != contact::PhaseStatus::kSolved) {
    result.status = contact::PhaseStatus::kBadInput;
    result.z = phase1.z;
    result.x = phase1.x;
    result.seconds = watch.Seconds();
    return;
  }
  result.torque_norm_phase1 = phase1.x.norm();
  const auto fall_back = [&](contact::PhaseStatus why, lcp::LcpStatus lcp_status) {
    result.status = contact::PhaseStatus::kFallback;
    result.failure = why;
    result.lcp.status = lcp_status;
    result.z = phase1.z;
    result.x = phase1.x;
  };
  try {
    MatrixX P;
    const contact::DenseQp qp = contact::BuildPhase2Qp(problem, phase1.z, phase1.x, params, &P);
    result.nullspace_dim = P.cols();
    if (P.cols() == 0) {  // nothing to choose: Phase I's distribution is the only one
      result.z = phase1.z;
      result.x = phase1.x;
      result.max_violation = 0.0;
      result.lcp.status = lcp::LcpStatus::kSolved;
      result.status = contact::PhaseStatus::kSolved;
    } else {
      const ReferenceResult r = solver.Solve(qp);
      result.lcp.pivots = r.iterations;
      result.max_violation = r.max_violation;
      const double scale = 1.0 + MaxAbs(phase1.z);
      if (Converged(r.status) && r.max_violation <= params.verify_tolerance * scale) {
        result.z = phase1.z + P * r.x;
        Vector6 v_b_plus;
        contact::TorquesFromImpulses(problem, result.z, result.x, v_b_plus);
        result.lcp.status = lcp::LcpStatus::kSolved;
        result.status = contact::PhaseStatus::kSolved;
      } else {
        fall_back(Converged(r.status) ? contact::PhaseStatus::kVerifyFailure
                                      : contact::PhaseStatus::kSolverFailure,
                  lcp::LcpStatus::kNumericalFailure);
      }
    }
  } catch (const std::invalid_argument&) {
    fall_back(contact::PhaseStatus::kBadInput, lcp::LcpStatus::kBadInput);
  }
  result.torque_norm = result.x.norm();
  result.objective = 0.5 * result.x.squaredNorm();
  result.seconds = watch.Seconds();
}

}  // namespace stance::reference
