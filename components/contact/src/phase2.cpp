#include "stance/contact/phase2.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "contact_terms.hpp"
#include "nullspace.hpp"
#include "stance/core/clock.hpp"

namespace stance::contact {

const char* ToString(Phase2Method method) {
  switch (method) {
    case Phase2Method::kNewton: return "newton";
    case Phase2Method::kLemke: return "lemke";
  }
  return "unknown";
}

const std::map<std::string, Phase2Method>& Phase2MethodNames() {
  static const std::map<std::string, Phase2Method> names{
      {ToString(Phase2Method::kNewton), Phase2Method::kNewton},
      {ToString(Phase2Method::kLemke), Phase2Method::kLemke}};
  return names;
}

namespace {

/// LCP size for n contacts: the 5n − r independent impulses, and the
/// multipliers of the r dependent impulses' signs and of the n friction rows.
Index Phase2LcpSize(Index n) { return 6 * n; }

/// Newton's warm start: at most this many edges are added to the last
/// optimum's active edges to make the first piece span the base wrenches.
constexpr int kMaxSpanningEdges = 12;

/// Rank of the vectors whose Gram matrix (6 × 6) this is: the pivots of its
/// pivoted LDLᵀ above 1e-12 of the largest (σ > 1e-6 σ_max; the Gram matrix
/// squares the singular values, so finer thresholds would count rounding).
Index RankOfGram(const Matrix6& gram) {
  const Eigen::LDLT<Matrix6> ldlt(gram);
  const double top = ldlt.vectorD().cwiseAbs().maxCoeff();
  if (!(top > 0.0)) return 0;
  Index rank = 0;
  for (Index k = 0; k < 6; ++k) rank += std::abs(ldlt.vectorD()[k]) > 1e-12 * top ? 1 : 0;
  return rank;
}

/// Solves L Lᵀ x = b in place (b becomes x), L the lower triangle of `llt`
/// (an in-place Cholesky factor, d × d), with `inv_diag` = 1 / diag(L).
/// Plain loops: at the dual's size (d = nq + 6 = 18 for the quadruped)
/// Eigen's triangular solvers spent more on dispatch than on arithmetic.
/// Both substitutions are chains of dependent steps, so the divisions are
/// made once per factor (two solves use it) and the back substitution's
/// dot products run on four partial sums.
template <typename Factor, typename InvDiag, typename Vector>
void CholeskySolveInPlace(const Factor& llt, const InvDiag& inv_diag, Vector& b) {
  const auto& L = llt.matrixLLT();
  const Index d = L.rows();
  double* const x = b.data();
  for (Index j = 0; j < d; ++j) {  // L y = b, by columns
    const double yj = x[j] * inv_diag[j];
    x[j] = yj;
    const double* const col = &L.coeffRef(0, j);
    for (Index i = j + 1; i < d; ++i) x[i] -= col[i] * yj;
  }
  for (Index i = d - 1; i >= 0; --i) {  // Lᵀ x = y: row i of Lᵀ is column i of L
    const double* const col = &L.coeffRef(0, i);
    double s0 = x[i], s1 = 0.0, s2 = 0.0, s3 = 0.0;
    Index j = i + 1;
    for (; j + 3 < d; j += 4) {
      s0 -= col[j] * x[j];
      s1 -= col[j + 1] * x[j + 1];
      s2 -= col[j + 2] * x[j + 2];
      s3 -= col[j + 3] * x[j + 3];
    }
    for (; j < d; ++j) s0 -= col[j] * x[j];
    x[i] = ((s0 + s1) + (s2 + s3)) * inv_diag[i];
  }
}

/// Scratch of kNewton: Γ, Y, Kᵀ and its active columns, H, and vectors.
std::size_t NewtonDoubles(Index nv, Index n) {
  const Index g = 4 * n, d = nv;  // nv = nq + 6: the dual's size
  return static_cast<std::size_t>(6 * g + nv * g + 2 * g * d + d * d + 5 * g + 6 * d + 2 * nv);
}

std::size_t Phase2Doubles(Index nv, Index n) {
  const Index m = 5 * n, size = Phase2LcpSize(n);
  const std::size_t lemke = static_cast<std::size_t>(nv * m         // R
                                  + 2 * m * 6    // Householder vectors, row-space basis
                                  + 2 * 6 * m    // E reduced, F
                                  + nv * 6 + nv * m  // W_B, W_y
                                  + n * m + n * 6    // K_f, K_B
                                  + size * size  // LCP matrix
                                  + 3 * size + 4 * m + 3 * nv + 12);
  return std::max(lemke, NewtonDoubles(nv, n));
}

}  // namespace

Phase2Workspace::Phase2Workspace(Index max_nv, Index max_contacts)
    : max_nv_(max_nv),
      max_contacts_(max_contacts),
      lcp_(Phase2LcpSize(max_contacts)),
      basis_(Phase2LcpSize(max_contacts)),
      columns_(5 * max_contacts),
      taken_(5 * max_contacts),
      edge_score_(static_cast<std::size_t>(4 * max_contacts)),
      arena_(Phase2Doubles(max_nv, max_contacts)) {}

void Phase2Solver::Solve(const ContactProblem& problem, const Phase1Result& phase1,
                         const Phase2Parameters& params, Phase2Workspace& ws, Phase2Result& result) {
  const Stopwatch clock;
  const Index nv = problem.nv(), nq = problem.nq(), n = problem.contacts();
  const Index m = 5 * n;
  result.method = params.method;
  result.lcp = lcp::LcpResult{};
  result.failure = PhaseStatus::kSolved;
  result.nullspace_dim = 0;
  result.max_violation = 0.0;
  if (result.beta.size() != 0 && params.method != Phase2Method::kNewton) result.beta.resize(0);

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

  ws.arena_.Reset();
  double objective_star = 0.0;
  const PhaseStatus solved =
      params.method == Phase2Method::kNewton
          ? SolveByNewton(problem, phase1, params, ws, result, &objective_star)
          : SolveByLemke(problem, phase1, params, ws, result, &objective_star);
  if (solved != PhaseStatus::kSolved) return fallback(solved);

  // Verify: feasible (the method put its distance from the optimal set's
  // affine hull, in impulse units, in max_violation), and no worse than
  // Phase I's own point.
  const double impulse_scale = 1.0 + phase1.z.cwiseAbs().maxCoeff();
  const double negativity = std::max(0.0, -result.z.minCoeff());
  result.z = result.z.cwiseMax(0.0);
  const double friction = internal::FrictionViolation(problem, result.z);
  result.max_violation = std::max({negativity, friction, result.max_violation});
  result.torque_norm = result.x.norm();
  const bool feasible = result.max_violation <= params.verify_tolerance * impulse_scale;
  const bool no_worse = result.objective <= objective_star * (1.0 + 1e-9) + 1e-12;
  if (!feasible || !no_worse || !result.x.allFinite()) return fallback(PhaseStatus::kVerifyFailure);
  result.lcp.verified = true;
  result.status = PhaseStatus::kSolved;
  result.seconds = clock.Seconds();
}

namespace {

/// Adds Phase I's point as the edges see it, b += R_b z* (6) [N·s, N·m·s]
/// and a += R_q z* / h (nq) [N·m, N] (a comes in holding x*), and returns
/// the rank of R_b (of its Gram matrix R_b R_bᵀ).
Index AddPhase1Point(const ContactProblem& problem, const VectorX& z_star, Vector6& b, VectorMap& a) {
  const Index nq = problem.nq(), n = problem.contacts();
  const double h = problem.h;
  Matrix6 gram = Matrix6::Zero();  // R_b R_bᵀ, for the rank of R_b
  for (Index i = 0; i < n; ++i) {
    const double c_n = z_star[i], c_s = z_star[n + i] - z_star[2 * n + i];
    const double c_t = z_star[3 * n + i] - z_star[4 * n + i];
    const auto N = problem.N.col(i), S = problem.S.col(i), T = problem.T.col(i);
    b.noalias() += c_n * N.head<6>() + c_s * S.head<6>() + c_t * T.head<6>();
    a.noalias() += (c_n * N.tail(nq) + c_s * S.tail(nq) + c_t * T.tail(nq)) / h;
    gram.noalias() += N.head<6>() * N.head<6>().transpose();
    gram.noalias() += 2.0 * (S.head<6>() * S.head<6>().transpose() + T.head<6>() * T.head<6>().transpose());
  }
  return RankOfGram(gram);
}

/// Rank of the base wrenches (columns of Γ, 6 × g) of the edges in `on`
/// (per edge, nonzero: in), or of all edges when `on` is nullptr.
Index RankOfEdges(const MatrixMap& Gamma, const std::uint8_t* on) {
  const Index g = Gamma.cols();
  Matrix6 gram_on = Matrix6::Zero();
  for (Index j = 0; j < g; ++j) {
    if (on == nullptr || on[j]) gram_on.noalias() += Gamma.col(j) * Gamma.col(j).transpose();
  }
  return RankOfGram(gram_on);
}

/// The piece of the dual that Newton's first step maximizes: into `mask`,
/// per edge (g = 4n, edge e of contact i at e n + i), 1 when active. Warm:
/// the last optimum's active edges (`score`, its k per edge, ≥ 0), grown to
/// span what `rank_b` (R_b's rank) says the edges can make; cold: all edges.
/// Γ: the edges' base wrenches (6 × g). Returns true when the start is cold.
bool ChooseFirstPiece(const MatrixMap& Gamma, Index rank_b, bool warm, const double* score,
                      std::uint8_t* mask) {
  const Index g = Gamma.cols(), n = g / 4;
  // The first step's piece must span the base wrenches the edges can make, or
  // its maximum is unbounded (the ridge then sends ν far off and Newton needs a
  // dozen iterations to come back). The optimum often has fewer active edges
  // than that (a sole's contact points share the load degenerately: 5 edges on
  // 64 contacts), so a warm piece that does not span gets, one at a time, the
  // edges that were nearest to turning on, until it spans. Failing that, it
  // gets all four edges of each contact it touches; failing that too, the
  // start is cold.
  bool cold = !warm;
  if (warm) {
    Matrix6 gram_on = Matrix6::Zero();
    for (Index j = 0; j < g; ++j) {
      mask[j] = score[j] >= 0.0 ? 1 : 0;
      if (mask[j]) gram_on.noalias() += Gamma.col(j) * Gamma.col(j).transpose();
    }
    Index rank = RankOfGram(gram_on);
    for (int added = 0; rank < rank_b && added < kMaxSpanningEdges; ++added) {
      Index nearest = -1;
      for (Index j = 0; j < g; ++j) {
        if (!mask[j] && (nearest < 0 || score[j] > score[nearest])) nearest = j;
      }
      if (nearest < 0) break;
      mask[nearest] = 1;
      gram_on.noalias() += Gamma.col(nearest) * Gamma.col(nearest).transpose();
      rank = RankOfGram(gram_on);
    }
    const Index full = rank < rank_b ? RankOfEdges(Gamma, nullptr) : rank;
    if (rank < full) {
      for (Index i = 0; i < n; ++i) {
        const std::uint8_t any = mask[i] | mask[n + i] | mask[2 * n + i] | mask[3 * n + i];
        for (Index e = 0; e < 4; ++e) mask[e * n + i] = any;
      }
      if (RankOfEdges(Gamma, mask) < full) cold = true;
    }
  }
  if (cold) {
    for (Index j = 0; j < g; ++j) mask[j] = 1;
  }
  return cold;
}

/// Newton's method on Phase II's scaled dual (SolveByNewton): θ = (y, ν)
/// (d = nq + 6 entries), over g = 4n edges with k = Ktᵀθ and β = max(k, 0)/ρ
/// per edge. Holds the scaled data by reference and its iterates and scratch
/// over the workspace's arena, taken in this order on construction.
struct NewtonDual {
  NewtonDual(Arena& arena, MatrixMap& scaled_Kt, VectorMap& scaled_a, const Vector6& scaled_b,
             double regularization, Index joints)
      : Kt(scaled_Kt),
        as(scaled_a),
        bs(scaled_b),
        rho(regularization),
        nq(joints),
        d(scaled_Kt.rows()),
        g(scaled_Kt.cols()),
        theta(arena.Vector(d)),
        grad(arena.Vector(d)),
        step(arena.Vector(d)),
        kb(arena.Vector(d)),
        inv_diag(arena.Vector(d)),
        k(arena.Vector(g)),
        dk(arena.Vector(g)),
        beta(arena.Vector(g)),
        active(arena.Matrix(d, g)),
        H(arena.Matrix(d, d)),
        kink_at(arena.Vector(g)) {}

  /// Maximizes the dual from θ = 0, its first piece the active edges of
  /// `mask` (g; then kept as the current piece). `order`: g ints of scratch.
  /// Returns kSolved, kPivotCap after `max_iterations`, or kNumericalFailure;
  /// `iterations` and `residual` (the gradient's largest entry) as it ends.
  lcp::LcpStatus Maximize(double tolerance, int max_iterations, std::uint8_t* mask, int* order,
                          int& iterations, double& residual);

  /// β from k, and the dual's gradient at θ into grad.
  void Gradient();
  /// The generalized Hessian over the active edges of `mask` into H's lower
  /// triangle (their columns of Kt gathered in `active`); returns their count.
  Index AssembleHessian(const std::uint8_t* mask);
  /// The Newton step H⁻¹ grad into step, over the first `active_count`
  /// columns of `active`; false when H is not positive definite.
  bool SolveNewtonStep(Index active_count);
  /// The exact line search's step length along `step` (dk = Ktᵀ step):
  /// 1, or where the directional derivative turns negative before.
  double LineSearch(int* order);

  MatrixMap& Kt;     ///< d × g: column j = edge j's (−Y_j/√s, Γ_j/‖Γ‖).
  VectorMap& as;     ///< a/√s (nq).
  const Vector6& bs; ///< b/‖Γ‖.
  const double rho;  ///< The regularization ε/s.
  const Index nq, d, g;
  VectorMap theta, grad, step, kb, inv_diag;  // d
  VectorMap k, dk, beta;                      // g
  MatrixMap active, H;                        // d × g, d × d
  VectorMap kink_at;                          // g: line search: where edge j turns on/off
};

lcp::LcpStatus NewtonDual::Maximize(double tolerance, int max_iterations, std::uint8_t* mask,
                                    int* order, int& iterations, double& residual) {
  theta.setZero();
  bool full_step = false;
  constexpr double kRoundingAllowance = 1e2;
  // k = Ktᵀθ is carried from step to step (k += t dk, with dk the product
  // the line search needs anyway) and recomputed once before convergence is
  // accepted, so the test reads k to rounding.
  k.setZero();  // θ = 0
  bool k_exact = true;
  for (;; ++iterations) {
    Gradient();
    if (!grad.allFinite()) return lcp::LcpStatus::kNumericalFailure;
    residual = grad.cwiseAbs().maxCoeff();
    // The active edges (the pieces of the dual) and whether they changed.
    bool same_pieces = iterations > 0;
    for (Index j = 0; same_pieces && j < g; ++j) same_pieces = (k[j] >= 0.0) == (mask[j] != 0);
    // Converged: the residual is at the tolerance, or a full Newton step kept
    // the same pieces — the dual is one quadratic there and the step landed on
    // its maximum, so what remains of the residual is rounding (amplified by
    // 1/ρ), accepted up to a looser bound.
    const bool converged =
        residual <= tolerance || (same_pieces && full_step && residual <= kRoundingAllowance * tolerance);
    if (converged && !k_exact) {  // evaluate again at the same θ with k exact
      k.noalias() = Kt.transpose() * theta;
      k_exact = true;
      --iterations;
      continue;
    }
    for (Index j = 0; iterations > 0 && j < g; ++j) mask[j] = k[j] >= 0.0 ? 1 : 0;
    if (converged) return lcp::LcpStatus::kSolved;
    if (iterations >= max_iterations) return lcp::LcpStatus::kPivotCap;

    if (!SolveNewtonStep(AssembleHessian(mask))) return lcp::LcpStatus::kNumericalFailure;
    dk.noalias() = Kt.transpose() * step;
    double t = 1.0;
    if (iterations > 0) {
      t = LineSearch(order);
      if (!(t > 0.0)) {  // no ascent along the step: rounding has won
        return lcp::LcpStatus::kNumericalFailure;
      }
    }
    full_step = t == 1.0;
    theta.noalias() += t * step;
    k.noalias() += t * dk;
    k_exact = false;
  }
}

void NewtonDual::Gradient() {
  beta = k.cwiseMax(0.0) / rho;
  kb.setZero();  // Ktβ = (−Yβ/√s, Γβ/‖Γ‖) over the edges with β > 0
  for (Index j = 0; j < g; ++j) {
    if (beta[j] > 0.0) kb.noalias() += beta[j] * Kt.col(j);
  }
  grad.head(nq) = -theta.head(nq) - as - kb.head(nq);
  grad.tail(6) = bs - kb.tail(6);
}

Index NewtonDual::AssembleHessian(const std::uint8_t* mask) {
  // Generalized Hessian of −g: diag(I, 0) + K_Aᵀ K_A / ρ over the active
  // edges (their columns of Kt gathered), plus a tiny ridge for a base
  // wrench the active edges do not span.
  Index na = 0;
  for (Index j = 0; j < g; ++j) {
    if (mask[j]) active.col(na++) = Kt.col(j);
  }
  const auto KA = active.leftCols(na);
  H.setZero();
  H.diagonal().head(nq).setOnes();
  // Only the lower triangle, which is all LLT reads. Many edges (a cold
  // start's first steps): the blocked rank-k update. Few (the usual warm
  // tick): one rank-1 update per edge, skipping the zeros of its column (an
  // edge moves only its own leg's joints: 3 of the quadruped's 12 rows),
  // which skips GEMM's packing and most of the arithmetic.
  if (na > 2 * d) {
    H.selfadjointView<Eigen::Lower>().rankUpdate(KA, 1.0 / rho);
  } else {
    for (Index e = 0; e < na; ++e) {
      const auto c = KA.col(e);
      for (Index j = 0; j < d; ++j) {
        if (c[j] == 0.0) continue;
        H.col(j).tail(d - j).noalias() += (c[j] / rho) * c.tail(d - j);
      }
    }
  }
  H.diagonal().array() += 1e-13 * (1.0 + H.diagonal().maxCoeff());
  return na;
}

bool NewtonDual::SolveNewtonStep(Index active_count) {
  const Index na = active_count;
  const auto KA = active.leftCols(na);
  Eigen::LLT<Eigen::Ref<MatrixX>> llt(H);
  if (llt.info() != Eigen::Success) return false;
  inv_diag = llt.matrixLLT().diagonal().cwiseInverse();
  step = grad;
  CholeskySolveInPlace(llt, inv_diag, step);
  // One step of iterative refinement against the Hessian without the ridge
  // (from the active edges; H now holds its factor), so the ridge does not
  // cost a Newton iteration where the active edges do span the wrench.
  if (na > 0) {
    auto dka = dk.head(na);
    dka.noalias() = KA.transpose() * step;
    kb.noalias() = KA * dka;
    kb /= rho;
  } else {
    kb.setZero();
  }
  kb.head(nq) += step.head(nq);
  kb = grad - kb;
  CholeskySolveInPlace(llt, inv_diag, kb);
  step += kb;
  return true;
}

double NewtonDual::LineSearch(int* order) {
  // Exact line search: the directional derivative φ'(t) of the dual along
  // the step is continuous, piecewise linear and nonincreasing,
  //     φ'(t) = c0 − t‖Δy‖² − Σ_j max(0, k_j + t dk_j) dk_j / ρ,
  // with a kink where an edge turns on or off (t_j = −k_j/dk_j). t = 1
  // unless φ' turns negative before; then its root, found exactly by
  // sweeping the kinks in (0, 1) in order.
  const double c0 = (-theta.head(nq) - as).dot(step.head(nq)) + bs.dot(step.tail(6));
  const double dy2 = step.head(nq).squaredNorm();
  double t = 1.0;
  double alpha = c0, slope_rate = dy2;  // φ'(t) = alpha − slope_rate t on the current piece
  Index kinks = 0;
  for (Index j = 0; j < g; ++j) {
    if (k[j] > 0.0 || (k[j] == 0.0 && dk[j] > 0.0)) {  // on just after t = 0
      alpha -= k[j] * dk[j] / rho, slope_rate += dk[j] * dk[j] / rho;
    }
    if (dk[j] != 0.0) {
      const double tj = -k[j] / dk[j];
      if (tj > 0.0 && tj < 1.0) kink_at[j] = tj, order[kinks++] = static_cast<int>(j);
    }
  }
  if (alpha - slope_rate < 0.0 || kinks > 0) {
    std::sort(order, order + kinks, [&](int x, int y) { return kink_at[x] < kink_at[y]; });
    double from = 0.0;
    bool found = false;
    for (Index e = 0; e <= kinks && !found; ++e) {
      const double to = e < kinks ? kink_at[order[e]] : 1.0;
      if (alpha - slope_rate * to <= 0.0) {  // the root is on [from, to]
        t = slope_rate > 0.0 ? std::clamp(alpha / slope_rate, from, to) : from;
        found = true;
      } else if (e < kinks) {  // edge order[e] turns on (dk > 0) or off (dk < 0) at `to`
        const Index j = order[e];
        const double sign = dk[j] > 0.0 ? 1.0 : -1.0;
        alpha -= sign * k[j] * dk[j] / rho;
        slope_rate += sign * dk[j] * dk[j] / rho;
        from = to;
      }
    }
  }
  return t;
}

/// Polish: the dual loses about log10(1/ρ) digits to cancellation in
/// Γᵀν − Yᵀy, so restore Γβ = b on the support to full precision by the
/// least-norm correction Γ_Aᵀ (Γ_A Γ_Aᵀ)⁻¹ (b − Γβ) (the objective moves at
/// second order in it). Γ: 6 × g; b: 6; β: g, in place.
void PolishOnSupport(const MatrixMap& Gamma, const Vector6& b, VectorMap& beta) {
  const Index g = Gamma.cols();
  Vector6 drift = b;
  drift.noalias() -= Gamma * beta;
  Matrix6 gram_a = Matrix6::Zero();
  for (Index j = 0; j < g; ++j) {
    if (beta[j] > 0.0) gram_a.noalias() += Gamma.col(j) * Gamma.col(j).transpose();
  }
  gram_a.diagonal().array() += 1e-14 * (1e-300 + gram_a.diagonal().maxCoeff());
  const Vector6 lambda = gram_a.ldlt().solve(drift);
  for (Index j = 0; j < g; ++j) {
    if (beta[j] > 0.0) beta[j] = std::max(0.0, beta[j] + Gamma.col(j).dot(lambda));
  }
}

}  // namespace

PhaseStatus Phase2Solver::SolveByNewton(const ContactProblem& problem, const Phase1Result& phase1,
                                        const Phase2Parameters& params, Phase2Workspace& ws,
                                        Phase2Result& result, double* objective_star) {
  const Stopwatch clock;
  const Index nq = problem.nq(), n = problem.contacts();
  const Index m = 5 * n, g = 4 * n, d = nq + 6;
  const double h = problem.h;
  const VectorX& z_star = phase1.z;
  Arena& arena = ws.arena_;

  // Edges' base wrenches Γ (6 × g) and joint torques Y (nq × g); b = R_b z*,
  // a = x* + R_q z* / h, so that x(β) = a − Y β on Γ β = b.
  MatrixMap Gamma = arena.Matrix(6, g);
  MatrixMap Y = arena.Matrix(nq, g);
  internal::EdgeImpulses(problem, 0, 6, 1.0, Gamma);
  internal::EdgeImpulses(problem, 6, nq, 1.0 / h, Y);
  Vector6 b = Vector6::Zero();
  VectorMap a = arena.Vector(nq);
  a = phase1.x;
  result.nullspace_dim = m - AddPhase1Point(problem, z_star, b, a);

  // Scaled so both dual blocks are of order one: the objective by s = ‖Y‖_F²
  // (so ε / s = regularization), the equality rows by ‖Γ‖_F.
  const double s = std::max(Y.squaredNorm(), 1e-300);
  const double eps = params.regularization * s;
  const double rho = params.regularization;
  const double ry = 1.0 / std::sqrt(s), rg = 1.0 / std::max(Gamma.norm(), 1e-300);
  // Kt (d × g): column j = edge j's (−Y_j/√s, Γ_j/‖Γ‖), so that
  // Ktᵀθ = Γᵀν − Yᵀy; stored by columns so that an edge's row of K is
  // contiguous.
  MatrixMap Kt = arena.Matrix(d, g);
  Kt.topRows(nq) = -ry * Y;
  Kt.bottomRows(6) = rg * Gamma;
  VectorMap as = arena.Vector(nq);
  as = ry * a;
  const Vector6 bs = rg * b;
  NewtonDual dual(arena, Kt, as, bs, rho, nq);

  // Start: θ = 0, where the dual's gradient is (−a, b) whatever the pieces,
  // and a first full step to the maximum of one piece — the previous tick's
  // active edges (warm), or all edges (cold: the problem without β ≥ 0).
  // β(θ) is too sensitive to θ (β = (Γᵀν − Yᵀy)/ε, a small difference of large
  // terms) for last tick's θ itself to be a useful start; its pieces are.
  int* order = ws.columns_.data();        // line search: kinks in order (4n ≤ 5n entries)
  std::uint8_t* mask = ws.taken_.data();  // per edge: active (4n ≤ 5n entries)
  // Last optimum's k_j = (Γᵀν − Yᵀy)_j per edge: ≥ 0 on its active edges; the
  // larger a negative one, the nearer that edge was to turning on.
  const double* score = ws.edge_score_.data();
  const bool warm = params.warm_start && ws.dual_size_ == d && ws.dual_edges_ == g;
  const Index rank_b = m - result.nullspace_dim;  // rank R_b ≥ rank Γ (equal when μ > 0)
  const bool cold = ChooseFirstPiece(Gamma, rank_b, warm, score, mask);
  result.lcp.warm_start =
      warm ? (cold ? lcp::WarmStart::kRejected : lcp::WarmStart::kAccepted) : lcp::WarmStart::kNone;
  ws.dual_size_ = -1;

  const double tolerance =
      params.newton_tolerance * (1.0 + as.cwiseAbs().maxCoeff() + bs.cwiseAbs().maxCoeff());
  double residual = std::numeric_limits<double>::infinity();
  int iterations = 0;
  const lcp::LcpStatus status =
      dual.Maximize(tolerance, params.max_newton_iterations, mask, order, iterations, residual);
  result.lcp.status = status;
  result.lcp.pivots = iterations;
  result.lcp.residual = residual;
  result.lcp.seconds = clock.Seconds();
  if (status != lcp::LcpStatus::kSolved) return PhaseStatus::kSolverFailure;
  VectorMap& k = dual.k;
  VectorMap& beta = dual.beta;
  std::copy(k.data(), k.data() + g, ws.edge_score_.begin());  // k is exact at convergence
  ws.dual_size_ = d;
  ws.dual_edges_ = g;

  PolishOnSupport(Gamma, b, beta);
  result.beta = beta;
  result.z.resize(m);
  internal::ImpulsesFromEdgeWeights(problem, beta, result.z);
  result.x = a;
  result.x.noalias() -= Y * beta;
  // Distance from the optimal set's hull: Γβ − b in impulse units.
  double column = 0.0;
  for (Index j = 0; j < g; ++j) column = std::max(column, Gamma.col(j).norm());
  Vector6 drift = -b;
  drift.noalias() += Gamma * beta;
  result.max_violation = drift.cwiseAbs().maxCoeff() / std::max(column, 1e-300);
  result.objective = 0.5 * result.x.squaredNorm() + 0.5 * eps * beta.squaredNorm();
  internal::EdgeWeights(problem, z_star, k);  // Phase I's point in β form
  *objective_star = 0.5 * phase1.x.squaredNorm() + 0.5 * eps * k.squaredNorm();
  return PhaseStatus::kSolved;
}

namespace {

/// Gauss–Jordan with complete pivoting on E (r × m, in place; E_B⁻¹E after):
/// picks r well-conditioned dependent impulses into `dependent` (r) and
/// marks them in `taken` (m, all 0 on entry). With `same_shape`, the
/// previous tick's dependent impulses (`previous`, r) are kept while their
/// pivots stay within a factor 4 of the best, so that the LCP's variables,
/// hence the warm-start basis, keep their meaning from tick to tick.
void PickDependentImpulses(MatrixMap& Er, bool same_shape, const int* previous, int* dependent,
                           std::uint8_t* taken) {
  const Index r = Er.rows(), m = Er.cols();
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
      const Index j = previous[k];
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
}

/// The LCP of Phase II's Lemke form over [y; z_B multipliers; friction
/// multipliers] (free_count + r + n = 6n), into mlcp (size × size) and qlcp
/// (size): the objective's Hessian H_y and gradient g_y in y (scaled by s),
/// and the rows z_B = c − F y ≥ 0 and friction (K_N − K_B F) y + K_B c ≥ 0.
/// F: r × free_count; W_y: nq × free_count; x1: nq; c: r; K_f: n × m
/// (friction rows on z); K_B: n × r; `independent`: free_count columns of z.
void AssembleLemkeLcp(const Phase2Parameters& params, double s, const MatrixMap& F,
                      const MatrixMap& W_y, const VectorMap& x1, const VectorMap& c,
                      const MatrixMap& K_f, const MatrixMap& K_B, const int* independent,
                      MatrixMap& mlcp, VectorMap& qlcp) {
  const Index r = F.rows(), free_count = F.cols(), n = K_f.rows();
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
}

}  // namespace

PhaseStatus Phase2Solver::SolveByLemke(const ContactProblem& problem, const Phase1Result& phase1,
                                       const Phase2Parameters& params, Phase2Workspace& ws,
                                       Phase2Result& result, double* objective_star) {
  const Index nv = problem.nv(), nq = problem.nq(), n = problem.contacts();
  const Index m = 5 * n;
  const double h = problem.h;
  Arena& arena = ws.arena_;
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
  const bool same_shape = ws.previous_rank_ == r && ws.previous_impulses_ == m;
  PickDependentImpulses(Er, same_shape, ws.previous_dependent_, dependent, taken);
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
  AssembleLemkeLcp(params, s, F, W_y, x1, c, K_f, K_B, independent, mlcp, qlcp);
  VectorMap solution = arena.Vector(size);
  if (!params.warm_start) ws.basis_.Clear();
  result.lcp = lcp::LemkeSolver::Solve(mlcp, qlcp, params.lemke, ws.lcp_, solution, &ws.basis_);
  if (!lcp::IsSolved(result.lcp.status)) return PhaseStatus::kSolverFailure;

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
  result.max_violation = r > 0 ? drift.cwiseAbs().maxCoeff() : 0.0;
  const VectorX& z_out = result.z;
  result.objective = 0.5 * result.x.squaredNorm() + 0.5 * eps * z_out.cwiseMax(0.0).squaredNorm();
  *objective_star = 0.5 * x_star.squaredNorm() + 0.5 * eps * z_star.squaredNorm();
  return PhaseStatus::kSolved;
}

}  // namespace stance::contact
