#include "stance/contact/phase2.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <Eigen/SVD>
#include <cmath>

#include "contact_terms.hpp"
#include "nullspace.hpp"
#include "stance/core/clock.hpp"

namespace stance::contact {

namespace {

/// LCP size for n contacts: the 5n − r independent impulses, and the
/// multipliers of the r dependent impulses' signs and of the n friction rows.
Index Phase2LcpSize(Index n) { return 6 * n; }

std::size_t Phase2Doubles(Index nv, Index n) {
  const Index m = 5 * n, size = Phase2LcpSize(n);
  return static_cast<std::size_t>(nv * m         // R
                                  + 2 * m * 6    // Householder vectors, row-space basis
                                  + 2 * 6 * m    // E reduced, F
                                  + nv * 6 + nv * m  // W_B, W_y
                                  + n * m + n * 6    // K_f, K_B
                                  + size * size  // LCP matrix
                                  + 3 * size + 4 * m + 3 * nv + 12);
}

}  // namespace

Phase2Workspace::Phase2Workspace(Index max_nv, Index max_contacts)
    : max_nv_(max_nv),
      max_contacts_(max_contacts),
      lcp_(Phase2LcpSize(max_contacts)),
      basis_(Phase2LcpSize(max_contacts)),
      columns_(5 * max_contacts),
      taken_(5 * max_contacts),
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

  // Eliminate the equality: Gauss–Jordan with complete pivoting on E picks r
  // well-conditioned dependent impulses z_B, so that E (z − z*) = 0 ⇔
  // z_B = c − F z_N (F: r × (m − r)), and the LCP runs on y = z_N ≥ 0 alone.
  MatrixMap Er = arena.Matrix(r, m);
  Er = Et.transpose();
  int* dependent = ws.columns_.data();      // r columns
  int* independent = dependent + r;         // m − r columns, increasing
  std::uint8_t* taken = ws.taken_.data();
  for (Index j = 0; j < m; ++j) taken[j] = 0;
  // The previous tick's dependent columns are kept while their pivots stay
  // within a factor 4 of the best, so that the LCP's variables, hence the
  // warm-start basis, keep their meaning from tick to tick.
  const bool same_shape = ws.previous_rank_ == r && ws.previous_impulses_ == m;
  for (Index k = 0; k < r; ++k) {
    Index best_i = k, best_j = -1;
    double best = -1.0;
    for (Index j = 0; j < m; ++j) {
      if (taken[j]) continue;
      for (Index i = k; i < r; ++i) {
        if (std::abs(Er(i, j)) > best) best = std::abs(Er(i, j)), best_i = i, best_j = j;
      }
    }
    if (same_shape) {
      const Index j = ws.previous_dependent_[k];
      for (Index i = k; !taken[j] && i < r; ++i) {
        if (std::abs(Er(i, j)) >= 0.25 * best) {
          best_i = i, best_j = j;
          break;
        }
      }
    }
    Er.row(k).swap(Er.row(best_i));
    Er.row(k) /= Er(k, best_j);
    for (Index i = 0; i < r; ++i) {
      if (i != k) Er.row(i) -= Er(i, best_j) * Er.row(k);
    }
    dependent[k] = static_cast<int>(best_j);
    taken[best_j] = 1;
  }
  ws.previous_rank_ = r;
  ws.previous_impulses_ = m;
  for (Index k = 0; k < r; ++k) ws.previous_dependent_[k] = dependent[k];
  const Index free_count = m - r;
  for (Index j = 0, a = 0; j < m; ++j) {
    if (!taken[j]) independent[a++] = static_cast<int>(j);
  }
  MatrixMap F = arena.Matrix(r, free_count);
  for (Index a = 0; a < free_count; ++a) F.col(a) = Er.col(independent[a]);
  VectorMap c = arena.Vector(r);  // c = E_B⁻¹ E z*
  c.noalias() = Er * z_star;

  // Objective in y, scaled by s = ‖W_z‖_F² (W_z = R_q / h) so the LCP's blocks
  // are of order one: ½‖x₁ − W_y y‖²/s + ½ε_rel (‖y‖² + ‖c − F y‖²), with
  // W_y = W_N − W_B F and x₁ = x* + W_z z* − W_B c.
  const double s = std::max(R_q.squaredNorm() / (h * h), 1e-300);
  const double eps = params.regularization * s;
  MatrixMap W_B = arena.Matrix(nq, r);
  for (Index k = 0; k < r; ++k) W_B.col(k) = R_q.col(dependent[k]) / h;
  MatrixMap W_y = arena.Matrix(nq, free_count);
  for (Index a = 0; a < free_count; ++a) W_y.col(a) = R_q.col(independent[a]) / h;
  W_y.noalias() -= W_B * F;
  VectorMap x1 = arena.Vector(nq);
  x1 = x_star;
  x1.noalias() += (1.0 / h) * (R_q * z_star);
  x1.noalias() -= W_B * c;

  // Friction rows on z = T y + t₀: (K_N − K_B F) y + K_B c ≥ 0.
  MatrixMap K_f = arena.Matrix(n, m);
  K_f.setZero();
  for (Index i = 0; i < n; ++i) {
    K_f(i, i) = problem.mu[i];
    for (Index k = 1; k <= 4; ++k) K_f(i, k * n + i) = -1.0;
  }
  MatrixMap K_B = arena.Matrix(n, r);
  for (Index k = 0; k < r; ++k) K_B.col(k) = K_f.col(dependent[k]);

  const Index size = free_count + r + n;  // = 6n
  MatrixMap mlcp = arena.Matrix(size, size);
  VectorMap qlcp = arena.Vector(size);
  auto H_y = mlcp.topLeftCorner(free_count, free_count);
  H_y.noalias() = W_y.transpose() * W_y;
  H_y /= s;
  H_y.noalias() += params.regularization * (F.transpose() * F);
  H_y.diagonal().array() += params.regularization;
  auto g_y = qlcp.head(free_count);
  g_y.noalias() = W_y.transpose() * x1;
  g_y /= -s;
  g_y.noalias() -= params.regularization * (F.transpose() * c);
  auto K = mlcp.block(free_count, 0, r + n, free_count);  // rows: z_B ≥ 0, then friction
  K.topRows(r) = -F;
  for (Index a = 0; a < free_count; ++a) K.bottomRows(n).col(a) = K_f.col(independent[a]);
  K.bottomRows(n).noalias() -= K_B * F;
  mlcp.topRightCorner(free_count, r + n) = -K.transpose();
  mlcp.bottomRightCorner(r + n, r + n).setZero();
  qlcp.segment(free_count, r) = c;
  qlcp.tail(n).noalias() = K_B * c;

  VectorMap solution = arena.Vector(size);
  if (!params.warm_start) ws.basis_.Clear();
  result.lcp = lcp::LemkeSolver::Solve(mlcp, qlcp, params.lemke, ws.lcp_, solution, &ws.basis_);
  if (!lcp::IsSolved(result.lcp.status)) return fallback(PhaseStatus::kSolverFailure);

  const auto y = solution.head(free_count);
  result.z.resize(m);
  for (Index a = 0; a < free_count; ++a) result.z[independent[a]] = y[a];
  VectorMap z_B = arena.Vector(r);
  z_B = c;
  z_B.noalias() -= F * y;
  for (Index k = 0; k < r; ++k) result.z[dependent[k]] = z_B[k];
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
