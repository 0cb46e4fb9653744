#include "stance/contact/phase1.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "contact_terms.hpp"
#include "stance/core/clock.hpp"

namespace stance::contact {

const char* ToString(PhaseStatus status) {
  switch (status) {
    case PhaseStatus::kSolved: return "solved";
    case PhaseStatus::kFallback: return "fallback";
    case PhaseStatus::kSolverFailure: return "solver_failure";
    case PhaseStatus::kVerifyFailure: return "verify_failure";
    case PhaseStatus::kBadInput: return "bad_input";
    case PhaseStatus::kSingularInertia: return "singular_inertia";
  }
  return "unknown";
}

namespace {

/// Doubles of scratch for nv generalized velocities and n contacts.
std::size_t Phase1Doubles(Index nv, Index n) {
  const Index m = 5 * n, size = 7 * n + 1;
  return static_cast<std::size_t>(nv * m + 6 * m + size * size + 3 * size + 2 * nv + 2 * n +
                                  4 * n * n + 4 * n);
}

}  // namespace

Phase1Workspace::Phase1Workspace(Index max_nv, Index max_contacts)
    : max_nv_(max_nv),
      max_contacts_(max_contacts),
      lcp_(7 * max_contacts + 1),
      basis_(7 * max_contacts + 1),
      frictionless_basis_(2 * max_contacts),
      arena_(Phase1Doubles(max_nv, max_contacts)) {}

void Phase1Solver::Solve(const ContactProblem& problem, const Phase1Parameters& params,
                         Phase1Workspace& ws, Phase1Result& result) {
  const Stopwatch clock;
  const Index nv = problem.nv(), nq = problem.nq(), n = problem.contacts();
  const Index m = 5 * n;
  const Index size = 7 * n + (params.limit_normal_impulse && n > 0 ? 1 : 0);
  const double h = problem.h;
  result.lcp = lcp::LcpResult{};
  result.frictionless = lcp::LcpResult{};
  result.kappa = 0.0;
  result.objective = 0.0;
  result.max_violation = 0.0;
  result.v_b_plus.setZero();
  auto fail = [&](PhaseStatus status) {
    result.status = status;
    result.x.setZero(nq);
    result.z.setZero(m);
    result.seconds = clock.Seconds();
  };
  if (!IsWellFormed(problem)) {  // sizes unknown: nothing to size the outputs by
    result.x.resize(0);
    result.z.resize(0);
    result.status = PhaseStatus::kBadInput;
    result.seconds = clock.Seconds();
    return;
  }
  if (nv > ws.max_nv_ || n > ws.max_contacts_) return fail(PhaseStatus::kBadInput);

  // Base block A and its Cholesky factor: the only factorization of M.
  const Matrix6 A = problem.M.topLeftCorner<6, 6>();
  const Eigen::LLT<Matrix6> llt(A);
  if (llt.info() != Eigen::Success) return fail(PhaseStatus::kSingularInertia);
  const auto B = problem.M.topRightCorner(6, nq);
  const auto C = problem.M.bottomRightCorner(nq, nq);
  const auto v_b = problem.v.head<6>();
  const auto v_q = problem.v.tail(nq);
  const auto f_b = problem.f.head<6>();
  const auto f_q = problem.f.tail(nq);

  Arena& arena = ws.arena_;
  arena.Reset();
  MatrixMap R = arena.Matrix(nv, m);
  internal::AssembleR(problem, R);
  const auto R_b = R.topRows(6);
  const auto R_q = R.bottomRows(nq);

  VectorMap vq_plus = arena.Vector(nq);
  vq_plus = v_q + h * problem.qdd_des;
  Vector6 Bqdd;
  Bqdd.noalias() = B * problem.qdd_des;
  const Vector6 p = v_b + llt.solve(h * (f_b - Bqdd));  // base velocity without contact
  Vector6 Bv;
  Bv.noalias() = B * vq_plus;
  const Vector6 u = p + llt.solve(Bv);

  MatrixMap Z = arena.Matrix(6, m);
  Z = R_b;
  llt.solveInPlace(Z);  // Z = A⁻¹ R_b

  // LCP of the KKT conditions: [G −Kᵀ; K 0] [z; λ] + [c; −d] = [s; t].
  MatrixMap mlcp = arena.Matrix(size, size);
  VectorMap qlcp = arena.Vector(size);
  auto G = mlcp.topLeftCorner(m, m);
  G.noalias() = R_b.transpose() * Z;
  auto K = mlcp.block(m, 0, 2 * n, m);  // friction rows, then no-penetration rows
  K.topRows(n).setZero();
  for (Index i = 0; i < n; ++i) {
    K(i, i) = problem.mu[i];
    for (Index k = 1; k <= 4; ++k) K(i, k * n + i) = -1.0;
  }
  const auto N_b = problem.N.topRows(6);
  const auto N_q = problem.N.bottomRows(nq);
  K.bottomRows(n).noalias() = N_b.transpose() * Z;
  mlcp.block(0, m, m, 2 * n) = -K.transpose();
  mlcp.block(m, m, 2 * n, 2 * n).setZero();
  qlcp.head(m).noalias() = R_b.transpose() * u;
  qlcp.segment(m, n).setZero();
  auto nonpen_offset = qlcp.segment(m + n, n);  // normal velocities at z = 0
  nonpen_offset.noalias() = N_b.transpose() * p;
  nonpen_offset.noalias() += N_q.transpose() * vq_plus;

  if (size > 7 * n) {
    // κ from the frictionless problem: the c_N block of the same LCP.
    MatrixMap normal_lcp = arena.Matrix(2 * n, 2 * n);
    VectorMap normal_q = arena.Vector(2 * n);
    VectorMap normal_solution = arena.Vector(2 * n);
    normal_lcp.topLeftCorner(n, n) = G.topLeftCorner(n, n);
    normal_lcp.bottomLeftCorner(n, n) = K.bottomLeftCorner(n, n);
    normal_lcp.topRightCorner(n, n) = -K.bottomLeftCorner(n, n).transpose();
    normal_lcp.bottomRightCorner(n, n).setZero();
    normal_q.head(n) = qlcp.head(n);
    normal_q.tail(n) = nonpen_offset;
    if (!params.warm_start) ws.frictionless_basis_.Clear();
    result.frictionless = lcp::LemkeSolver::Solve(normal_lcp, normal_q, params.lemke, ws.lcp_,
                                                  normal_solution, &ws.frictionless_basis_);
    if (!lcp::IsSolved(result.frictionless.status)) return fail(PhaseStatus::kSolverFailure);
    result.kappa = normal_solution.head(n).sum();
    // Row κ − 1ᵀc_N ≥ 0 and its multiplier's column.
    mlcp.row(size - 1).setZero();
    mlcp.col(size - 1).setZero();
    mlcp.row(size - 1).head(n).setConstant(-1.0);
    mlcp.col(size - 1).head(n).setConstant(1.0);
    qlcp[size - 1] = result.kappa;
  }
  VectorMap solution = arena.Vector(size);
  if (!params.warm_start) ws.basis_.Clear();
  result.lcp = lcp::LemkeSolver::Solve(mlcp, qlcp, params.lemke, ws.lcp_, solution, &ws.basis_);
  if (!lcp::IsSolved(result.lcp.status)) return fail(PhaseStatus::kSolverFailure);

  result.z = solution.head(m);
  result.v_b_plus.noalias() = Z * result.z;
  result.v_b_plus += p;
  const Vector6 dv_b = result.v_b_plus - v_b;
  result.x.resize(nq);
  result.x.noalias() = B.transpose() * dv_b;
  result.x.noalias() += h * (C * problem.qdd_des);
  result.x.noalias() -= R_q * result.z;
  result.x /= h;
  result.x -= f_q;

  VectorMap Gz = arena.Vector(m);
  Gz.noalias() = G * result.z;
  result.objective = 0.5 * result.z.dot(Gz) + qlcp.head(m).dot(result.z);

  // Check the contact solution itself, not only the LCP residual.
  VectorMap normal_velocity = arena.Vector(n);
  normal_velocity.noalias() = N_b.transpose() * result.v_b_plus;
  normal_velocity.noalias() += N_q.transpose() * vq_plus;
  const double friction_violation = internal::FrictionViolation(problem, result.z);
  const double penetration = n > 0 ? std::max(0.0, -normal_velocity.minCoeff()) : 0.0;
  result.max_violation = std::max(friction_violation, penetration);
  const double impulse_scale = 1.0 + (m > 0 ? result.z.cwiseAbs().maxCoeff() : 0.0);
  const double velocity_scale = 1.0 + problem.v.cwiseAbs().maxCoeff() + p.cwiseAbs().maxCoeff();
  if (friction_violation > params.verify_tolerance * impulse_scale ||
      penetration > params.verify_tolerance * velocity_scale || !result.x.allFinite()) {
    return fail(PhaseStatus::kVerifyFailure);
  }
  result.status = PhaseStatus::kSolved;
  result.seconds = clock.Seconds();
}

}  // namespace stance::contact
