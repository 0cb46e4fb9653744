// Tests of Lemke's algorithm on factored matrices
// (components/lcp/include/stance/lcp/low_rank_lemke.hpp): random monotone
// low-rank LCPs of the contact form checked on their own conditions and
// against the dense solver, degenerate problems, infeasibility, the
// support bound, warm starts, the no-allocation promise and bad input.
#include "stance/lcp/low_rank_lemke.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "stance/core/allocation_counter.hpp"
#include "stance/lcp/lemke.hpp"

namespace stance::lcp {
namespace {

/// M = LᵀL + AᵀB − BᵀA (PSD: the symmetric part is LᵀL) as U Vᵀ with
/// U = [Lᵀ Aᵀ −Bᵀ], V = [Lᵀ Bᵀ Aᵀ]: the shape of Phase I's KKT matrix.
struct Factored {
  MatrixX U, V;
  MatrixX M() const { return U * V.transpose(); }
};

Factored RandomMonotone(Index n, Index rank_sym, Index rank_skew, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  auto random = [&](Index rows, Index cols) {
    MatrixX X(rows, cols);
    for (Index i = 0; i < rows; ++i)
      for (Index j = 0; j < cols; ++j) X(i, j) = g(rng);
    return X;
  };
  const MatrixX L = random(rank_sym, n), A = random(rank_skew, n), B = random(rank_skew, n);
  Factored f;
  f.U.resize(n, rank_sym + 2 * rank_skew);
  f.V.resize(n, rank_sym + 2 * rank_skew);
  f.U << L.transpose(), A.transpose(), -B.transpose();
  f.V << L.transpose(), B.transpose(), A.transpose();
  return f;
}

/// q for which a solution with the given support exists: z* ≥ 0 on a random
/// set of `support` entries, w* ≥ 0 elsewhere (some exactly 0: degenerate).
VectorX FeasibleQ(const MatrixX& M, Index support, std::mt19937& rng) {
  const Index n = M.rows();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VectorX z = VectorX::Zero(n), w = VectorX::Zero(n);
  std::vector<Index> order(n);
  for (Index i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  for (Index k = 0; k < n; ++k) {
    if (k < support) {
      z[order[k]] = u(rng);
    } else if (u(rng) < 0.7) {
      w[order[k]] = u(rng);
    }
  }
  return w - M * z;
}

struct Solved {
  LcpResult result;
  VectorX z;
};

Solved SolveLowRank(const Factored& f, const VectorX& q, LcpBasis* basis = nullptr,
                    LemkeParameters params = {}) {
  LowRankLcpWorkspace ws(q.size(), f.U.cols());
  Solved s;
  s.z = VectorX::Constant(q.size(), 42.0);
  s.result = LowRankLemkeSolver::Solve(f.U, f.V, q, params, ws, s.z, basis);
  return s;
}

TEST(LowRankLemke, SolvesRandomMonotoneLowRankProblems) {
  std::mt19937 rng(11);
  int solved = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Index n = 5 + trial % 60, rank_sym = 1 + trial % 6, rank_skew = trial % 4;
    const Factored f = RandomMonotone(n, rank_sym, rank_skew, rng);
    const MatrixX M = f.M();
    const VectorX q = FeasibleQ(M, std::min<Index>(rank_sym, n), rng);
    const Solved s = SolveLowRank(f, q);
    ASSERT_TRUE(IsSolved(s.result.status)) << "trial " << trial << ": " << ToString(s.result.status);
    EXPECT_TRUE(s.result.verified);
    const double scale = 1.0 + q.cwiseAbs().maxCoeff();
    EXPECT_LT(LcpResidual(M, q, s.z), 1e-8 * scale) << "trial " << trial;
    EXPECT_NEAR(s.result.residual, LcpResidual(M, q, s.z), 1e-12 * scale);
    ++solved;
  }
  EXPECT_EQ(solved, 300);
}

TEST(LowRankLemke, AgreesWithTheDenseSolverOnSymmetricProblems) {
  // For symmetric PSD M the LCP is a convex QP over z ≥ 0, where M z is the
  // same at every solution: both solvers must give the same M z.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const Index n = 8 + trial % 40, rank = 1 + trial % 7;
    const Factored f = RandomMonotone(n, rank, 0, rng);
    const MatrixX M = f.M();
    const VectorX q = FeasibleQ(M, rank, rng);
    const Solved low = SolveLowRank(f, q);
    LcpWorkspace ws(n);
    VectorX z_dense(n);
    const LcpResult dense = LemkeSolver::Solve(M, q, {}, ws, z_dense);
    ASSERT_TRUE(IsSolved(low.result.status)) << trial;
    ASSERT_TRUE(IsSolved(dense.status)) << trial;
    EXPECT_LT((M * low.z - M * z_dense).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + q.cwiseAbs().maxCoeff()))
        << trial;
  }
}

TEST(LowRankLemke, SolutionHasAtMostRankNonzeros) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Factored f = RandomMonotone(80, 4, 1, rng);  // r = 6
    const VectorX q = FeasibleQ(f.M(), 4, rng);
    const Solved s = SolveLowRank(f, q);
    ASSERT_TRUE(IsSolved(s.result.status));
    EXPECT_LE((s.z.array() > 0.0).count(), f.U.cols()) << trial;
  }
}

TEST(LowRankLemke, TerminatesOnDegenerateProblemsWithRepeatedRows) {
  // Contact LCPs repeat rows (several contacts on one rigid foot) and have
  // many zero entries in q: ratio-test ties everywhere.
  std::mt19937 rng(8);
  int solved = 0;
  for (int trial = 0; trial < 100; ++trial) {
    Factored base = RandomMonotone(6, 3, 1, rng);
    Factored f;
    const Index copies = 2 + trial % 5;
    f.U.resize(6 * copies, base.U.cols());
    f.V.resize(6 * copies, base.V.cols());
    for (Index c = 0; c < copies; ++c) {
      f.U.middleRows(6 * c, 6) = base.U;
      f.V.middleRows(6 * c, 6) = base.V;
    }
    const MatrixX M = f.M();
    VectorX q = FeasibleQ(M, 2, rng);
    for (Index i = 0; i < q.size(); ++i) {
      if (std::abs(q[i]) < 0.3) q[i] = 0.0;
    }
    q[0] = -1.0;  // not trivial
    const Solved s = SolveLowRank(f, q);
    // Whatever the outcome, it is a verdict, never a hang or an unverified point.
    if (IsSolved(s.result.status)) {
      ++solved;
      EXPECT_LT(LcpResidual(M, q, s.z), 1e-8 * (1.0 + q.cwiseAbs().maxCoeff())) << trial;
    } else {
      EXPECT_EQ(s.result.status, LcpStatus::kRayTermination) << trial;
      // Cross-check with the dense solver: a ray there too.
      LcpWorkspace ws(q.size());
      VectorX z(q.size());
      EXPECT_EQ(LemkeSolver::Solve(M, q, {}, ws, z).status, LcpStatus::kRayTermination) << trial;
    }
    EXPECT_LT(s.result.pivots, 20 * q.size() + 100);
  }
  std::printf("degenerate problems solved: %d of 100 (the rest: rays, confirmed dense)\n", solved);
  EXPECT_GT(solved, 50);
}

TEST(LowRankLemke, ReportsRayTerminationOnAnInfeasibleProblem) {
  // w₁ + w₂ = −2 whatever z: no solution. M = [1 −1; −1 1] = u uᵀ.
  Factored f;
  f.U.resize(2, 1);
  f.U << 1.0, -1.0;
  f.V = f.U;
  const VectorX q = VectorX::Constant(2, -1.0);
  const Solved s = SolveLowRank(f, q);
  EXPECT_EQ(s.result.status, LcpStatus::kRayTermination);
  EXPECT_FALSE(s.result.verified);
  EXPECT_TRUE(s.z.isZero());
}

TEST(LowRankLemke, TrivialWhenQIsNonNegative) {
  std::mt19937 rng(1);
  const Factored f = RandomMonotone(10, 3, 1, rng);
  const Solved s = SolveLowRank(f, VectorX::LinSpaced(10, 0.0, 1.0));
  EXPECT_EQ(s.result.status, LcpStatus::kTrivial);
  EXPECT_TRUE(s.z.isZero());
}

TEST(LowRankLemke, WarmStartFromThePreviousBasisTakesNoPivots) {
  std::mt19937 rng(21);
  const Factored f = RandomMonotone(60, 6, 4, rng);
  const MatrixX M = f.M();
  const VectorX q = FeasibleQ(M, 6, rng);
  LowRankLcpWorkspace ws(60, f.U.cols());
  LcpBasis basis(60);
  VectorX z(60);
  const LcpResult cold = LowRankLemkeSolver::Solve(f.U, f.V, q, {}, ws, z, &basis);
  ASSERT_TRUE(IsSolved(cold.status));
  EXPECT_GT(cold.pivots, 0);
  // A nearby problem whose solution keeps the same basis.
  const VectorX q2 = q + 1e-9 * VectorX::Ones(60);
  const LcpResult warm = LowRankLemkeSolver::Solve(f.U, f.V, q2, {}, ws, z, &basis);
  ASSERT_TRUE(IsSolved(warm.status));
  EXPECT_EQ(warm.warm_start, WarmStart::kAccepted);
  EXPECT_EQ(warm.pivots, 0);
  EXPECT_LT(LcpResidual(M, q2, z), 1e-8 * (1.0 + q2.cwiseAbs().maxCoeff()));
}

TEST(LowRankLemke, WarmStartFromAStaleBasisStillSolves) {
  std::mt19937 rng(22);
  const Factored f = RandomMonotone(60, 6, 4, rng);
  const MatrixX M = f.M();
  LowRankLcpWorkspace ws(60, f.U.cols());
  LcpBasis basis(60);
  VectorX z(60);
  for (int trial = 0; trial < 30; ++trial) {
    const VectorX q = FeasibleQ(M, 6, rng);  // unrelated problems: the basis is stale
    const LcpResult r = LowRankLemkeSolver::Solve(f.U, f.V, q, {}, ws, z, &basis);
    ASSERT_TRUE(IsSolved(r.status)) << trial;
    EXPECT_LT(LcpResidual(M, q, z), 1e-8 * (1.0 + q.cwiseAbs().maxCoeff())) << trial;
    if (trial > 0 && r.status == LcpStatus::kSolved) {
      EXPECT_NE(r.warm_start, WarmStart::kNone);
    }
  }
}

TEST(LowRankLemke, SolveAllocatesNothingOnceTheWorkspaceIsSized) {
  std::mt19937 rng(4);
  const Index n = 201;
  const Factored f = RandomMonotone(n, 6, 4, rng);  // r = 14, Phase I's rank at 40 contacts
  const MatrixX M = f.M();
  const VectorX q = FeasibleQ(M, 6, rng);
  LowRankLcpWorkspace ws(n, f.U.cols());
  LcpBasis basis(n);
  VectorX z(n);
  std::size_t allocations = 0;
  LcpResult cold, warm;
  {
    CountAllocations counter;
    cold = LowRankLemkeSolver::Solve(f.U, f.V, q, {}, ws, z, &basis);
    warm = LowRankLemkeSolver::Solve(f.U, f.V, q, {}, ws, z, &basis);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(IsSolved(cold.status));
  EXPECT_TRUE(IsSolved(warm.status));
}

TEST(LowRankLemke, RejectsBadInput) {
  std::mt19937 rng(2);
  const Factored f = RandomMonotone(10, 3, 1, rng);
  const VectorX q = -VectorX::Ones(10);
  LowRankLcpWorkspace small_rank(10, 4);  // r = 5 does not fit
  VectorX z(10);
  EXPECT_EQ(LowRankLemkeSolver::Solve(f.U, f.V, q, {}, small_rank, z).status, LcpStatus::kBadInput);
  LowRankLcpWorkspace ws(10, 5);
  EXPECT_EQ(LowRankLemkeSolver::Solve(f.U, f.V.topRows(9), q, {}, ws, z).status, LcpStatus::kBadInput);
  VectorX bad_q = q;
  bad_q[3] = NAN;
  EXPECT_EQ(LowRankLemkeSolver::Solve(f.U, f.V, bad_q, {}, ws, z).status, LcpStatus::kBadInput);
  EXPECT_TRUE(z.isZero());
}

}  // namespace
}  // namespace stance::lcp
