#include "stance/contact/phase2.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>

#include "contact_terms.hpp"
#include "nullspace.hpp"
#include "stance/core/clock.hpp"

namespace stance::contact {

namespace {

/// LCP size for n contacts: z (5n), friction multipliers (n), and both signs
/// of the ≤ 6 row-space equalities.
Index Phase2LcpSize(Index n) { return 6 * n + 12; }

std::size_t Phase2Doubles(Index nv, Index n) {
  const Index m = 5 * n, size = Phase2LcpSize(n);
  return static_cast<std::size_t>(nv * m         // R
                                  + 2 * m * 6    // Householder vectors, row-space basis
                                  + size * size  // LCP matrix
                                  + 3 * size + 4 * m + 2 * nv);
}

}  // namespace

Phase2Workspace::Phase2Workspace(Index max_nv, Index max_contacts)
    : max_nv_(max_nv),
      max_contacts_(max_contacts),
      lcp_(Phase2LcpSize(max_contacts)),
      basis_(Phase2LcpSize(max_contacts)),
      arena_(Phase2Doubles(max_nv, max_contacts)) {}

void Phase2Solver::Solve(const ContactProblem& problem, const Phase1Result& phase1,
                         const Phase2Parameters& params, Phase2Workspace& ws, Phase2Result& result) {
  const Stopwatch clock;
  const Index nv = problem.nv(), nq = problem.nq(), n = problem.contacts();
  const Index m = 5 * n;
  const double h = problem.h;
  result.lcp = lcp::LcpResult{};
  result.failure = PhaseStatus::kSolved;
  result.nullspace_dim = 0;
  result.max_violation = 0.0;

  // Phase I's answer is the fallback for every failure below.
  auto fallback = [&](PhaseStatus why) {
    result.status = PhaseStatus::kFallback;
    result.failure = why;
    result.z = phase1.z;
    result.x = phase1.x;
    result.torque_norm_phase1 = phase1.x.norm();
    result.torque_norm = result.torque_norm_phase1;
    result.seconds = clock.Seconds();
  };
  if (phase1.status != PhaseStatus::kSolved || !IsWellFormed(problem) || phase1.z.size() != m ||
      phase1.x.size() != nq) {
    result.status = PhaseStatus::kBadInput;
    result.failure = PhaseStatus::kBadInput;
    result.z = phase1.z;
    result.x = phase1.x;
    result.seconds = clock.Seconds();
    return;
  }
  if (nv > ws.max_nv_ || n > ws.max_contacts_) return fallback(PhaseStatus::kBadInput);
  result.torque_norm_phase1 = phase1.x.norm();
  if (n == 0) {  // nothing to redistribute
    result.status = PhaseStatus::kSolved;
    result.z = phase1.z;
    result.x = phase1.x;
    result.torque_norm = result.torque_norm_phase1;
    result.objective = 0.5 * phase1.x.squaredNorm();
    result.seconds = clock.Seconds();
    return;
  }

  Arena& arena = ws.arena_;
  arena.Reset();
  MatrixMap R = arena.Matrix(nv, m);
  internal::AssembleR(problem, R);
  const auto R_q = R.bottomRows(nq);
  const VectorX& z_star = phase1.z;
  const auto& x_star = phase1.x;

  // E (r × 5n): orthonormal rows spanning the row space of R_b, from its SVD.
  // z ∈ z* + null(R_b)  ⇔  E (z − z*) = 0.
  MatrixMap householder = arena.Matrix(m, 6);
  MatrixMap row_space = arena.Matrix(m, 6);
  VectorMap work = arena.Vector(m);
  const Index r = internal::SubspaceBySvd(R.topRows(6), params.rank_tolerance,
                                          internal::Subspace::kRowSpace, householder, row_space,
                                          work.data());
  result.nullspace_dim = m - r;
  const auto Et = row_space.leftCols(r);

  // In z: ½‖x* − W_z (z − z*)‖² + ½ε‖z‖² with W_z = R_q / h, scaled by
  // s = ‖W_z‖_F² so that the LCP's blocks are of order one.
  const double s = std::max(R_q.squaredNorm() / (h * h), 1e-300);
  const double eps = params.regularization * s;
  const Index size = 5 * n + n + 2 * r;
  MatrixMap mlcp = arena.Matrix(size, size);
  VectorMap qlcp = arena.Vector(size);
  auto Hz = mlcp.topLeftCorner(m, m);
  Hz.noalias() = R_q.transpose() * R_q;
  Hz /= h * h * s;
  Hz.diagonal().array() += params.regularization;
  VectorMap x0 = arena.Vector(nq);  // x at z = 0 along the affine map
  x0 = x_star;
  x0.noalias() += (1.0 / h) * (R_q * z_star);
  qlcp.head(m).noalias() = R_q.transpose() * x0;
  qlcp.head(m) *= -1.0 / (h * s);
  auto K = mlcp.block(m, 0, n + 2 * r, m);  // constraint rows: friction, E, −E
  K.topRows(n).setZero();
  for (Index i = 0; i < n; ++i) {
    K(i, i) = problem.mu[i];
    for (Index k = 1; k <= 4; ++k) K(i, k * n + i) = -1.0;
  }
  K.middleRows(n, r) = Et.transpose();
  K.bottomRows(r) = -Et.transpose();
  mlcp.topRightCorner(m, n + 2 * r) = -K.transpose();
  mlcp.bottomRightCorner(n + 2 * r, n + 2 * r).setZero();
  qlcp.segment(m, n).setZero();
  auto Ez = qlcp.segment(m + n, r);
  Ez.noalias() = Et.transpose() * z_star;
  qlcp.tail(r) = Ez;
  Ez = -Ez;

  VectorMap solution = arena.Vector(size);
  if (!params.warm_start) ws.basis_.Clear();
  result.lcp = lcp::LemkeSolver::Solve(mlcp, qlcp, params.lemke, ws.lcp_, solution, &ws.basis_);
  if (!lcp::IsSolved(result.lcp.status)) return fallback(PhaseStatus::kSolverFailure);

  result.z = solution.head(m);
  VectorMap dz = arena.Vector(m);
  dz = result.z - z_star;
  result.x = x_star;
  result.x.noalias() -= (1.0 / h) * (R_q * dz);
  VectorMap drift = arena.Vector(r);  // E (z − z*): must vanish
  drift.noalias() = Et.transpose() * dz;

  // Verify: feasible, and no worse than Phase I's own point (w = 0).
  const double impulse_scale = 1.0 + z_star.cwiseAbs().maxCoeff();
  const double negativity = std::max(0.0, -result.z.minCoeff());
  result.z = result.z.cwiseMax(0.0);
  const double friction = internal::FrictionViolation(problem, result.z);
  const double off_nullspace = r > 0 ? drift.cwiseAbs().maxCoeff() : 0.0;
  result.max_violation = std::max({negativity, friction, off_nullspace});
  result.torque_norm = result.x.norm();
  result.objective = 0.5 * result.x.squaredNorm() + 0.5 * eps * result.z.squaredNorm();
  const double objective_star = 0.5 * x_star.squaredNorm() + 0.5 * eps * z_star.squaredNorm();
  const bool feasible = result.max_violation <= params.verify_tolerance * impulse_scale;
  const bool no_worse = result.objective <= objective_star * (1.0 + 1e-9) + 1e-12;
  if (!feasible || !no_worse || !result.x.allFinite()) return fallback(PhaseStatus::kVerifyFailure);
  result.status = PhaseStatus::kSolved;
  result.seconds = clock.Seconds();
}

}  // namespace stance::contact
