// Tests of Lemke's algorithm (components/lcp/include/stance/lcp/lemke.hpp):
// textbook LCPs with known solutions, random monotone LCPs checked against
// brute-force enumeration, degenerate problems, must-fail problems, the
// exponential Murty problem, warm starts and the no-allocation promise.
#include "stance/lcp/lemke.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>

#include "stance/core/allocation_counter.hpp"

namespace stance::lcp {
namespace {

struct Solved {
  LcpResult result;
  VectorX z;
};

Solved SolveLcp(const MatrixX& M, const VectorX& q, LcpBasis* basis = nullptr,
                LemkeParameters params = {}) {
  LcpWorkspace ws(q.size());
  Solved s;
  s.z = VectorX::Constant(q.size(), 42.0);
  s.result = LemkeSolver::Solve(M, q, params, ws, s.z, basis);
  return s;
}

/// Every complementary basis of a small LCP, to know whether a solution exists
/// and what it is, independently of Lemke.
bool BruteForceSolve(const MatrixX& M, const VectorX& q, VectorX* z_out) {
  const Index n = q.size();
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    // z_i basic for bits set; solve M_aa z_a = -q_a.
    std::vector<Index> a;
    for (Index i = 0; i < n; ++i)
      if (mask & (1u << i)) a.push_back(i);
    VectorX z = VectorX::Zero(n);
    if (!a.empty()) {
      MatrixX Maa(a.size(), a.size());
      VectorX qa(a.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        qa[i] = q[a[i]];
        for (std::size_t j = 0; j < a.size(); ++j) Maa(i, j) = M(a[i], a[j]);
      }
      Eigen::FullPivLU<MatrixX> lu(Maa);
      if (!lu.isInvertible()) continue;
      const VectorX za = lu.solve(-qa);
      for (std::size_t i = 0; i < a.size(); ++i) z[a[i]] = za[i];
    }
    if (LcpResidual(M, q, z) < 1e-9) {
      if (z_out) *z_out = z;
      return true;
    }
  }
  return false;
}

MatrixX RandomPsd(Index n, Index rank, std::mt19937& rng, double skew = 0.0) {
  std::normal_distribution<double> g(0.0, 1.0);
  MatrixX A(rank, n);
  for (Index i = 0; i < rank; ++i)
    for (Index j = 0; j < n; ++j) A(i, j) = g(rng);
  MatrixX S(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) S(i, j) = g(rng);
  return A.transpose() * A + skew * (S - S.transpose());
}

TEST(Lemke, SolvesTwoByTwoTextbookProblem) {
  // 2 z1 + z2 = 5, z1 + 2 z2 = 6  →  z = (4/3, 7/3), w = 0.
  MatrixX M(2, 2);
  M << 2, 1, 1, 2;
  VectorX q(2);
  q << -5, -6;
  const Solved s = SolveLcp(M, q);
  ASSERT_EQ(s.result.status, LcpStatus::kSolved);
  EXPECT_TRUE(s.result.verified);
  EXPECT_NEAR(s.z[0], 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.z[1], 7.0 / 3.0, 1e-12);
  EXPECT_LT(s.result.residual, 1e-12);
}

TEST(Lemke, SolvesProblemWithOneActiveComplementarityPair) {
  // z = (2, 0): w1 = 0, w2 = 2 - 1 = 1 > 0.
  MatrixX M(2, 2);
  M << 1, 0, 1, 1;
  VectorX q(2);
  q << -2, -1;
  const Solved s = SolveLcp(M, q);
  ASSERT_EQ(s.result.status, LcpStatus::kSolved);
  EXPECT_NEAR(s.z[0], 2.0, 1e-12);
  EXPECT_NEAR(s.z[1], 0.0, 1e-12);
}

TEST(Lemke, ReportsTrivialSolutionWhenQIsNonnegative) {
  const MatrixX M = MatrixX::Identity(3, 3);
  const VectorX q = VectorX::Constant(3, 1.0);
  LcpBasis basis(3);
  const Solved s = SolveLcp(M, q, &basis);
  EXPECT_EQ(s.result.status, LcpStatus::kTrivial);
  EXPECT_TRUE(s.result.verified);
  EXPECT_EQ(s.result.pivots, 0);
  EXPECT_TRUE(s.z.isZero());
  EXPECT_EQ(basis.size, 3);
}

TEST(Lemke, MatchesBruteForceOnRandomPositiveDefiniteProblems) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Index n = 1 + trial % 8;
    const MatrixX M = RandomPsd(n, n, rng, 0.5) + 0.1 * MatrixX::Identity(n, n);
    VectorX q(n);
    for (Index i = 0; i < n; ++i) q[i] = g(rng);
    VectorX z_ref;
    ASSERT_TRUE(BruteForceSolve(M, q, &z_ref));  // P-matrix: unique solution
    const Solved s = SolveLcp(M, q);
    ASSERT_TRUE(IsSolved(s.result.status)) << "trial " << trial << ": " << ToString(s.result.status);
    EXPECT_LT((s.z - z_ref).cwiseAbs().maxCoeff(), 1e-8 * (1 + z_ref.norm())) << "trial " << trial;
  }
}

TEST(Lemke, SolvesRandomFeasiblePositiveSemidefiniteProblems) {
  // Monotone LCPs built around a known complementary point, so they are
  // feasible; rank-deficient M makes them degenerate like contact LCPs.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const Index n = 2 + trial % 30;
    const Index rank = 1 + trial % std::max<Index>(1, n / 2);
    const MatrixX M = RandomPsd(n, rank, rng, trial % 2 ? 1.0 : 0.0);
    VectorX z0 = VectorX::Zero(n), w0 = VectorX::Zero(n);
    for (Index i = 0; i < n; ++i) {
      const double r = u(rng);
      if (r < 0.4) {
        z0[i] = u(rng);
      } else if (r < 0.8) {
        w0[i] = u(rng);
      }  // else both zero: degenerate
    }
    const VectorX q = w0 - M * z0;
    const Solved s = SolveLcp(M, q);
    ASSERT_TRUE(IsSolved(s.result.status)) << "trial " << trial << " n=" << n << ": "
                                            << ToString(s.result.status);
    EXPECT_TRUE(s.result.verified);
    EXPECT_GE(s.z.minCoeff(), 0.0);
    EXPECT_LT(LcpResidual(M, q, s.z), 1e-8 * (1 + q.cwiseAbs().maxCoeff()));
  }
}

TEST(Lemke, TerminatesOnHighlyDegenerateProblem) {
  // Many identical rows and a q with ties: without an anti-cycling rule the
  // ratio test has many equal candidates at every pivot.
  const Index n = 12;
  MatrixX M = MatrixX::Ones(n, n);
  M.diagonal().array() += 1.0;
  M.block(0, 0, 6, 6).setConstant(1.0);
  const VectorX q = VectorX::Constant(n, -1.0);
  const Solved s = SolveLcp(M, q);
  ASSERT_TRUE(IsSolved(s.result.status)) << ToString(s.result.status);
  EXPECT_LT(LcpResidual(M, q, s.z), 1e-9);
}

TEST(Lemke, ReportsRayTerminationOnInfeasibleMonotoneProblem) {
  // w1 + w2 = -2 for every z: no solution, and M is PSD so Lemke must say so.
  MatrixX M(2, 2);
  M << 1, -1, -1, 1;
  const VectorX q = VectorX::Constant(2, -1.0);
  ASSERT_FALSE(BruteForceSolve(M, q, nullptr));
  const Solved s = SolveLcp(M, q);
  EXPECT_EQ(s.result.status, LcpStatus::kRayTermination);
  EXPECT_FALSE(s.result.verified);
  EXPECT_TRUE(s.z.isZero()) << "the output is cleared on failure";
}

TEST(Lemke, ReportsRayTerminationOnBimatrixGameProblem) {
  // The LCP of a bimatrix game, M = [0 A; Bᵀ 0] with positive payoffs and
  // q = -1, always has solutions (Nash equilibria), but M is not
  // copositive-plus and Lemke with covering vector 1 ends on a ray. That is
  // correct behaviour for this class and must be reported, not hidden.
  MatrixX A(2, 2), B(2, 2);
  A << 1, 3, 2, 1;
  B << 3, 1, 1, 2;
  MatrixX M = MatrixX::Zero(4, 4);
  M.topRightCorner(2, 2) = A;
  M.bottomLeftCorner(2, 2) = B.transpose();
  const VectorX q = VectorX::Constant(4, -1.0);
  ASSERT_TRUE(BruteForceSolve(M, q, nullptr));
  const Solved s = SolveLcp(M, q);
  EXPECT_EQ(s.result.status, LcpStatus::kRayTermination);
  EXPECT_TRUE(s.z.isZero());
}

MatrixX MurtyMatrix(Index n) {
  // Murty (1978): 1 on the diagonal, 2 above it. A P-matrix on which Lemke
  // needs 2ⁿ − 1 pivots with q = -1.
  MatrixX M = MatrixX::Zero(n, n);
  for (Index i = 0; i < n; ++i) {
    M(i, i) = 1.0;
    for (Index j = i + 1; j < n; ++j) M(i, j) = 2.0;
  }
  return M.transpose();
}

TEST(Lemke, PivotCountOnMurtyProblemGrowsExponentially) {
  int previous = 0;
  for (Index n = 2; n <= 8; ++n) {
    LemkeParameters params;
    params.max_pivots = 100000;
    const Solved s = SolveLcp(MurtyMatrix(n), VectorX::Constant(n, -1.0), nullptr, params);
    ASSERT_TRUE(IsSolved(s.result.status)) << "n=" << n;
    if (previous > 0) {
      EXPECT_GE(s.result.pivots, 2 * previous - 1) << "n=" << n;
    }
    previous = s.result.pivots;
  }
  EXPECT_GE(previous, 1 << 7);
}

TEST(Lemke, StopsCleanlyAtThePivotCapOnMurtyProblem) {
  const Index n = 24;  // 2²⁴ pivots uncapped
  const Solved s = SolveLcp(MurtyMatrix(n), VectorX::Constant(n, -1.0));
  EXPECT_EQ(s.result.status, LcpStatus::kPivotCap);
  EXPECT_EQ(s.result.pivots, 20 * n + 100) << "the default cap";
  EXPECT_TRUE(s.z.isZero());
  EXPECT_FALSE(s.result.verified);
}

TEST(Lemke, RejectsMalformedInput) {
  LcpWorkspace ws(3);
  VectorX z(3);
  MatrixX M = MatrixX::Identity(3, 3);
  VectorX q = VectorX::Constant(3, -1.0);
  M(1, 2) = std::nan("");
  EXPECT_EQ(LemkeSolver::Solve(M, q, {}, ws, z).status, LcpStatus::kBadInput);
  M(1, 2) = 0.0;
  q[0] = INFINITY;
  EXPECT_EQ(LemkeSolver::Solve(M, q, {}, ws, z).status, LcpStatus::kBadInput);
  EXPECT_EQ(LemkeSolver::Solve(MatrixX::Identity(2, 3), VectorX::Ones(2), {}, ws, z.head(2)).status,
            LcpStatus::kBadInput);
  LcpWorkspace small(2);
  EXPECT_EQ(LemkeSolver::Solve(MatrixX::Identity(3, 3), VectorX::Constant(3, -1.0), {}, small, z).status,
            LcpStatus::kBadInput)
      << "n above the workspace capacity";
}

TEST(Lemke, WarmStartFromTheOptimalBasisNeedsNoPivots) {
  std::mt19937 rng(3);
  const Index n = 20;
  const MatrixX M = RandomPsd(n, 6, rng, 0.3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VectorX z0 = VectorX::Zero(n), w0 = VectorX::Zero(n);
  for (Index i = 0; i < n; ++i) (i % 3 == 0 ? z0 : w0)[i] = 0.5 + u(rng);
  const VectorX q = w0 - M * z0;
  LcpBasis basis(n);
  const Solved cold = SolveLcp(M, q, &basis);
  ASSERT_TRUE(IsSolved(cold.result.status));
  EXPECT_EQ(cold.result.warm_start, WarmStart::kNone);
  ASSERT_EQ(basis.size, n);

  // A nearby problem, as in the next control tick.
  const VectorX q2 = q + 1e-4 * VectorX::Ones(n);
  const Solved warm = SolveLcp(M, q2, &basis);
  ASSERT_TRUE(IsSolved(warm.result.status));
  EXPECT_EQ(warm.result.warm_start, WarmStart::kAccepted);
  EXPECT_EQ(warm.result.pivots, 0);
  EXPECT_LT(LcpResidual(M, q2, warm.z), 1e-9);
  const Solved reference = SolveLcp(M, q2);
  EXPECT_LT((warm.z - reference.z).norm(), 1e-8);
}

TEST(Lemke, WarmStartFromAnotherProblemStillSolves) {
  std::mt19937 rng(5);
  const Index n = 15;
  const MatrixX M = RandomPsd(n, n, rng, 0.2) + 0.1 * MatrixX::Identity(n, n);
  std::normal_distribution<double> g(0.0, 1.0);
  LcpBasis basis(n);
  for (int tick = 0; tick < 20; ++tick) {
    VectorX q(n);
    for (Index i = 0; i < n; ++i) q[i] = g(rng);
    const Solved s = SolveLcp(M, q, &basis);
    ASSERT_TRUE(IsSolved(s.result.status)) << "tick " << tick;
    EXPECT_LT(LcpResidual(M, q, s.z), 1e-9);
  }
}

TEST(Lemke, SingularWarmBasisIsRejectedAndSolvedCold) {
  MatrixX M(2, 2);
  M << 1, 1, 1, 1;  // M_αα singular for α = {0, 1}
  VectorX q(2);
  q << -1, -1;
  LcpBasis basis(2);
  basis.z_basic = {1, 1};
  basis.size = 2;
  const Solved s = SolveLcp(M, q, &basis);
  ASSERT_TRUE(IsSolved(s.result.status));
  EXPECT_EQ(s.result.warm_start, WarmStart::kRejected);
  EXPECT_LT(LcpResidual(M, q, s.z), 1e-12);
}

TEST(Lemke, SolveDoesNotAllocateOnceTheWorkspaceIsSized) {
  std::mt19937 rng(13);
  const Index capacity = 40;
  LcpWorkspace ws(capacity);
  LcpBasis basis(capacity);
  VectorX zbuf(capacity);
  std::vector<MatrixX> Ms;
  std::vector<VectorX> qs;
  for (Index n : {40, 28, 40, 13, 40}) {
    Ms.push_back(RandomPsd(n, 6, rng, 0.5));
    VectorX z0 = VectorX::Zero(n), w0 = VectorX::Zero(n);
    for (Index i = 0; i < n; ++i) (i % 2 ? z0 : w0)[i] = 1.0 + i % 3;
    qs.push_back(w0 - Ms.back() * z0);
  }
  std::size_t allocations = 0;
  int solved = 0;
  {
    CountAllocations count;
    for (std::size_t k = 0; k < Ms.size(); ++k) {
      const Index n = qs[k].size();
      const LcpResult r = LemkeSolver::Solve(Ms[k], qs[k], {}, ws, zbuf.head(n), &basis);
      solved += IsSolved(r.status);
    }
    allocations = count.count();
  }
  EXPECT_EQ(solved, 5);
  EXPECT_EQ(allocations, 0u);
}

TEST(Lemke, StatusNamesAreStable) {
  EXPECT_STREQ(ToString(LcpStatus::kSolved), "solved");
  EXPECT_STREQ(ToString(LcpStatus::kTrivial), "trivial");
  EXPECT_STREQ(ToString(LcpStatus::kRayTermination), "ray_termination");
  EXPECT_STREQ(ToString(LcpStatus::kPivotCap), "pivot_cap");
  EXPECT_STREQ(ToString(LcpStatus::kNumericalFailure), "numerical_failure");
  EXPECT_STREQ(ToString(LcpStatus::kBadInput), "bad_input");
}

}  // namespace
}  // namespace stance::lcp
