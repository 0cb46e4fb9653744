#include "stance/contact/phase1.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "contact_terms.hpp"
#include "stance/core/clock.hpp"

namespace stance::contact {

const char* ToString(Phase1LcpForm form) {
  switch (form) {
    case Phase1LcpForm::kFactored: return "factored";
    case Phase1LcpForm::kDense: return "dense";
  }
  return "unknown";
}

const std::map<std::string, Phase1LcpForm>& Phase1LcpFormNames() {
  static const std::map<std::string, Phase1LcpForm> names{
      {ToString(Phase1LcpForm::kFactored), Phase1LcpForm::kFactored},
      {ToString(Phase1LcpForm::kDense), Phase1LcpForm::kDense}};
  return names;
}

const char* ToString(Phase1Objective objective) {
  switch (objective) {
    case Phase1Objective::kTracking: return "tracking";
    case Phase1Objective::kPaper: return "paper";
  }
  return "unknown";
}

const std::map<std::string, Phase1Objective>& Phase1ObjectiveNames() {
  static const std::map<std::string, Phase1Objective> names{
      {ToString(Phase1Objective::kTracking), Phase1Objective::kTracking},
      {ToString(Phase1Objective::kPaper), Phase1Objective::kPaper}};
  return names;
}

bool TracksBaseTarget(const ContactProblem& problem, Phase1Objective objective) {
  return objective == Phase1Objective::kTracking && problem.base_velocity_des.size() == 6;
}

namespace {

/// Rank of the factored KKT matrix: base wrench (6) and no-penetration rows
/// (6) through the base block, plus the κ row and its column (2).
constexpr Index kFactoredRank = 14;

/// Doubles of scratch for nv generalized velocities and n contacts (the
/// larger of the two LCP forms, plus what both share).
std::size_t Phase1Doubles(Index nv, Index n) {
  const Index m = 5 * n, size = 7 * n + 1;
  const Index dense = size * size + 3 * size + 4 * n * n + 4 * n + 6 * m;
  const Index factored_size = 5 * n + 1;
  const Index factored = 2 * factored_size * kFactoredRank + 2 * factored_size + 12 * 4 * n +
                         6 * n + 2 * (2 * n) * (kFactoredRank - 2) + 3 * 2 * n;
  // Both: the dense form is the factored one's fallback within one tick.
  return static_cast<std::size_t>(nv * m + 2 * nv + 2 * n + n + dense + factored);
}

}  // namespace

Phase1Workspace::Phase1Workspace(Index max_nv, Index max_contacts)
    : max_nv_(max_nv),
      max_contacts_(max_contacts),
      lcp_(7 * max_contacts + 1),
      basis_(7 * max_contacts + 1),
      frictionless_basis_(2 * max_contacts),
      factored_lcp_(5 * max_contacts + 1, kFactoredRank),
      factored_basis_(5 * max_contacts + 1),
      factored_frictionless_basis_(2 * max_contacts),
      arena_(Phase1Doubles(max_nv, max_contacts)) {}

namespace {

/// Fills the factors U, V (rows × cols as below) of the KKT matrix of
///     minimize ½ βᵀ Γᵀ A⁻¹ Γ β + uᵀ Γ β   s.t.  β ≥ 0,
///              N_bᵀ A⁻¹ Γ β + r ≥ 0      (no penetration, n rows),
///              κ − 1ᵀ β ≥ 0              (when with_kappa),
/// over [β (g); λ (n); λ_κ], where Γ (6 × g) holds the base wrench of each
/// variable, YΓ = A⁻¹Γ and YN = A⁻¹N_b:
///     M = [ΓᵀYΓ  −ΓᵀYN_b  1;  N_bᵀYΓ  0  0;  −1ᵀ  0  0] = U Vᵀ,
///     U = [ΓᵀY 0 1 0; 0 N_bᵀY 0 0; 0 0 0 −1],  V = [Γᵀ Γᵀ 0 1; −N_bᵀ 0 0 0; 0 0 1 0].
/// The two last columns exist only with κ (rank 12 or 14).
template <typename G, typename YG, typename NB, typename YNB>
void FactorKkt(const G& Gamma, const YG& YGamma, const NB& N_b, const YNB& YN, bool with_kappa,
               MatrixMap U, MatrixMap V) {
  const Index g = Gamma.cols(), n = N_b.cols();
  U.setZero();
  V.setZero();
  U.block(0, 0, g, 6) = YGamma.transpose();
  U.block(g, 6, n, 6) = YN.transpose();
  V.block(0, 0, g, 6) = Gamma.transpose();
  V.block(0, 6, g, 6) = Gamma.transpose();
  V.block(g, 0, n, 6) = -N_b.transpose();
  if (with_kappa) {
    U.block(0, 12, g, 1).setOnes();
    U(g + n, 13) = -1.0;
    V.block(0, 13, g, 1).setOnes();
    V(g + n, 12) = 1.0;
  }
}

}  // namespace

bool Phase1Solver::SolveDense(const ContactProblem& problem, const Phase1Parameters& params,
                              const Eigen::LLT<Matrix6>& llt, const Vector6& u,
                              const VectorMap& nonpen_offset, Index size, Phase1Workspace& ws,
                              Phase1Result& result, Vector6& xi) {
  const Index nv = problem.nv(), n = problem.contacts(), m = 5 * n;
  const auto N_b = problem.N.topRows(6);
  Arena& arena = ws.arena_;
  MatrixMap R = arena.Matrix(nv, m);
  internal::AssembleR(problem, R);
  const auto R_b = R.topRows(6);
  MatrixMap Z = arena.Matrix(6, m);
  Z = R_b;
  llt.solveInPlace(Z);  // Z = A⁻¹ R_b

  // The design note's LCP of the KKT conditions:
  // [G −Kᵀ; K 0] [z; λ] + [c; −d] = [s; t].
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
  K.bottomRows(n).noalias() = N_b.transpose() * Z;
  mlcp.block(0, m, m, 2 * n) = -K.transpose();
  mlcp.block(m, m, 2 * n, 2 * n).setZero();
  qlcp.head(m).noalias() = R_b.transpose() * u;
  qlcp.segment(m, n).setZero();
  qlcp.segment(m + n, n) = nonpen_offset;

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
    if (!lcp::IsSolved(result.frictionless.status)) return false;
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
  const int pivots_before = result.lcp.pivots;
  result.lcp = lcp::LemkeSolver::Solve(mlcp, qlcp, params.lemke, ws.lcp_, solution, &ws.basis_);
  if (result.lcp_form != params.lcp_form) result.lcp.pivots += pivots_before;
  if (!lcp::IsSolved(result.lcp.status)) return false;

  result.z = solution.head(m);
  xi.noalias() = R_b * result.z;
  return true;
}

namespace {

/// Phase I's answer from its base wrench ξ = R_b z (6) [N·s, N·m·s] and z:
/// v_b⁺ = p + A⁻¹ξ, the joint torques x = (Bᵀ(v_b⁺ − v_b) + h C q̈_des −
/// R_q z)/h − f_q (nq) [N·m, N], and the objective. `p`: the base velocity
/// without contact (6); `u`: c = R_bᵀu (6); `llt`: A's Cholesky factor.
void RecoverJointTorques(const ContactProblem& problem, const Eigen::LLT<Matrix6>& llt,
                         const Vector6& p, const Vector6& u, const Vector6& xi,
                         Phase1Result& result) {
  const Index nq = problem.nq();
  const double h = problem.h;
  const auto B = problem.M.topRightCorner(6, nq);
  const auto C = problem.M.bottomRightCorner(nq, nq);
  const auto v_b = problem.v.head<6>();
  const auto f_q = problem.f.tail(nq);
  const Vector6 dv_contact = llt.solve(xi);
  result.v_b_plus = p + dv_contact;
  const Vector6 dv_b = result.v_b_plus - v_b;
  result.x.resize(nq);
  result.x.noalias() = B.transpose() * dv_b;
  result.x.noalias() += h * (C * problem.qdd_des);
  internal::SubtractGeneralizedImpulse(problem, result.z, 6, nq, result.x);  // − R_q z
  result.x /= h;
  result.x -= f_q;

  // ½ zᵀGz + cᵀz = ½ ξᵀA⁻¹ξ + uᵀξ.
  result.objective = 0.5 * xi.dot(dv_contact) + u.dot(xi);
}

/// Checks the contact solution itself, not only the LCP residual: friction
/// cones and no penetration at v⁺ = (v_b⁺, v_q⁺) within the verify tolerance,
/// and finite torques; sets result.max_violation. `N`: the contact normals
/// (nv × n); `p`: the base velocity without contact (6); `vq_plus`: v_q⁺ (nq).
bool ContactSolutionHolds(const ContactProblem& problem, const Phase1Parameters& params,
                          const Eigen::Map<const MatrixX>& N, const Vector6& p,
                          const VectorMap& vq_plus, Arena& arena, Phase1Result& result) {
  const Index nq = problem.nq(), n = problem.contacts(), m = 5 * n;
  const auto N_b = N.topRows(6);
  const auto N_q = N.bottomRows(nq);
  VectorMap normal_velocity = arena.Vector(n);
  normal_velocity.noalias() = N_b.transpose() * result.v_b_plus;
  normal_velocity.noalias() += N_q.transpose() * vq_plus;
  const double friction_violation = internal::FrictionViolation(problem, result.z);
  const double penetration = n > 0 ? std::max(0.0, -normal_velocity.minCoeff()) : 0.0;
  result.max_violation = std::max(friction_violation, penetration);
  const double impulse_scale = 1.0 + (m > 0 ? result.z.cwiseAbs().maxCoeff() : 0.0);
  const double velocity_scale = 1.0 + problem.v.cwiseAbs().maxCoeff() + p.cwiseAbs().maxCoeff();
  return !(friction_violation > params.verify_tolerance * impulse_scale ||
           penetration > params.verify_tolerance * velocity_scale || !result.x.allFinite());
}

}  // namespace

PhaseStatus Phase1Solver::SolveFactored(const ContactProblem& problem,
                                        const Phase1Parameters& params,
                                        const Eigen::LLT<Matrix6>& llt, const Vector6& u,
                                        const Eigen::Map<const MatrixX>& N,
                                        const VectorMap& nonpen_offset, Index size,
                                        Phase1Workspace& ws, Phase1Result& result, Vector6& xi) {
  const Index n = problem.contacts(), m = 5 * n;
  const auto N_b = N.topRows(6);
  Arena& arena = ws.arena_;
  // β ordering: edge k (n̂+μŝ, n̂−μŝ, n̂+μt̂, n̂−μt̂) of contact i at k n + i.
  const Index g = 4 * n;
  MatrixMap Gamma = arena.Matrix(6, g);
  internal::EdgeImpulses(problem, 0, 6, 1.0, Gamma);
  // A⁻¹ by triangular solves with the Cholesky factor. An explicit 6 × 6
  // inverse was 13 % faster on a warm 40-contact tick but changed the
  // rounding enough that one 64-contact Phase I of stance-bench came out
  // 1.3e-5 of its scale above ODE's objective: that LCP is ill-conditioned.
  MatrixMap YGamma = arena.Matrix(6, g);
  YGamma = Gamma;
  llt.solveInPlace(YGamma);
  MatrixMap YN = arena.Matrix(6, n);
  YN = N_b;
  llt.solveInPlace(YN);

  const bool with_kappa = size > 7 * n;
  if (with_kappa) {
    // κ from the frictionless problem over [c_N; λ]: Γ = N_b.
    MatrixMap U0 = arena.Matrix(2 * n, kFactoredRank - 2), V0 = arena.Matrix(2 * n, kFactoredRank - 2);
    FactorKkt(N_b, YN, N_b, YN, false, U0, V0);
    VectorMap q0 = arena.Vector(2 * n);
    q0.head(n).noalias() = N_b.transpose() * u;
    q0.tail(n) = nonpen_offset;
    VectorMap normal_solution = arena.Vector(2 * n);
    if (!params.warm_start) ws.factored_frictionless_basis_.Clear();
    result.frictionless = lcp::LowRankLemkeSolver::Solve(U0, V0, q0, params.lemke, ws.factored_lcp_,
                                                         normal_solution,
                                                         &ws.factored_frictionless_basis_);
    if (!lcp::IsSolved(result.frictionless.status)) return PhaseStatus::kSolverFailure;
    result.kappa = normal_solution.head(n).sum();
  }
  const Index fsize = g + n + (with_kappa ? 1 : 0);
  const Index rank = with_kappa ? kFactoredRank : kFactoredRank - 2;
  MatrixMap U = arena.Matrix(fsize, rank), V = arena.Matrix(fsize, rank);
  FactorKkt(Gamma, YGamma, N_b, YN, with_kappa, U, V);
  VectorMap qf = arena.Vector(fsize);
  qf.head(g).noalias() = Gamma.transpose() * u;
  qf.segment(g, n) = nonpen_offset;
  if (with_kappa) qf[fsize - 1] = result.kappa;
  VectorMap solution = arena.Vector(fsize);
  if (!params.warm_start) ws.factored_basis_.Clear();
  result.lcp = lcp::LowRankLemkeSolver::Solve(U, V, qf, params.lemke, ws.factored_lcp_, solution,
                                              &ws.factored_basis_);
  if (lcp::IsSolved(result.lcp.status)) {
    // z from β, opposite tangential components netted: R z = Γ β exactly.
    const auto beta = solution.head(g);
    result.z.resize(m);
    internal::ImpulsesFromEdgeWeights(problem, beta, result.z);
    xi.noalias() = Gamma * beta;
    return PhaseStatus::kSolved;
  }
  if (!params.dense_fallback) return PhaseStatus::kSolverFailure;
  // The same QP in the dense form (tests/contact: a trot's turning ticks
  // where the factored pivots lost accuracy and the dense form solved).
  result.factored_failure = result.lcp.status;
  result.lcp_form = Phase1LcpForm::kDense;
  ws.factored_basis_.Clear();
  return PhaseStatus::kFallback;
}

void Phase1Solver::Solve(const ContactProblem& problem, const Phase1Parameters& params,
                         Phase1Workspace& ws, Phase1Result& result) {
  const Stopwatch clock;
  const Index nv = problem.nv(), nq = problem.nq(), n = problem.contacts();
  const Index m = 5 * n;
  const bool tracking = TracksBaseTarget(problem, params.objective);
  const Index size = 7 * n + (params.limit_normal_impulse && !tracking && n > 0 ? 1 : 0);
  const double h = problem.h;
  result.lcp = lcp::LcpResult{};
  result.factored_failure = lcp::LcpStatus::kSolved;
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
  const auto v_b = problem.v.head<6>();
  const auto v_q = problem.v.tail(nq);
  const auto f_b = problem.f.head<6>();

  Arena& arena = ws.arena_;
  arena.Reset();

  VectorMap vq_plus = arena.Vector(nq);
  vq_plus = v_q + h * problem.qdd_des;
  Vector6 Bqdd;
  Bqdd.noalias() = B * problem.qdd_des;
  const Vector6 p = v_b + llt.solve(h * (f_b - Bqdd));  // base velocity without contact
  // c = R_bᵀ u: u = p − v_b,des⁺ (tracking), p + A⁻¹ B v_q⁺ (paper).
  Vector6 u;
  if (tracking) {
    u = p - problem.base_velocity_des;
  } else {
    Vector6 Bv;
    Bv.noalias() = B * vq_plus;
    u = p + llt.solve(Bv);
  }

  // With no contacts N is nv × 0 with a null data pointer, and a block of it
  // would offset that null pointer (undefined behaviour; UBSan, fuzz_cdr):
  // view it over arena storage then (nothing is read).
  const Eigen::Map<const MatrixX> N(n > 0 ? problem.N.data() : arena.Matrix(nv, 1).data(), nv, n);
  const auto N_b = N.topRows(6);
  const auto N_q = N.bottomRows(nq);
  VectorMap nonpen_offset = arena.Vector(n);  // normal velocities at z = 0
  nonpen_offset.noalias() = N_b.transpose() * p;
  nonpen_offset.noalias() += N_q.transpose() * vq_plus;
  // Base wrench ξ = R_b z of the solution; v_b⁺ = p + A⁻¹ ξ.
  Vector6 xi = Vector6::Zero();

  bool solved = false;
  result.lcp_form = params.lcp_form;
  if (params.lcp_form == Phase1LcpForm::kFactored) {
    const PhaseStatus factored =
        SolveFactored(problem, params, llt, u, N, nonpen_offset, size, ws, result, xi);
    if (factored == PhaseStatus::kSolverFailure) return fail(PhaseStatus::kSolverFailure);
    solved = factored == PhaseStatus::kSolved;
  }
  if (!solved && !SolveDense(problem, params, llt, u, nonpen_offset, size, ws, result, xi)) {
    return fail(PhaseStatus::kSolverFailure);
  }
  RecoverJointTorques(problem, llt, p, u, xi, result);
  if (!ContactSolutionHolds(problem, params, N, p, vq_plus, arena, result)) {
    return fail(PhaseStatus::kVerifyFailure);
  }
  result.status = PhaseStatus::kSolved;
  result.seconds = clock.Seconds();
}

}  // namespace stance::contact
