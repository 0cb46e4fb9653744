// Ipopt and ODE's Dantzig agree with known optima on small QPs, report
// failure on infeasible ones, and agree with each other on contact QPs.
#include <gtest/gtest.h>

#include <random>

#include "stance/contact/qp_form.hpp"
#include "stance/reference/dantzig_qp.hpp"
#include "stance/reference/ipopt_qp.hpp"
#include "stance/synthetic/generators.hpp"

namespace stance::reference {
namespace {

using contact::DenseQp;

DenseQp MakeQp(MatrixX H, VectorX c, MatrixX A, VectorX b, bool nonnegative) {
  DenseQp qp;
  qp.H = std::move(H);
  qp.c = std::move(c);
  qp.A = std::move(A);
  qp.b = std::move(b);
  qp.nonnegative = nonnegative;
  return qp;
}

bool Succeeded(const ReferenceResult& r) {
  return r.status == ReferenceStatus::kSolved || r.status == ReferenceStatus::kAcceptable;
}

/// Both solvers on qp: expect success, the known objective and (if given) x.
void ExpectBothSolve(const DenseQp& qp, double objective, const VectorX* x_star, double tol) {
  IpoptQpSolver ipopt;
  DantzigQpSolver dantzig;
  for (const ReferenceResult& r : {ipopt.Solve(qp), dantzig.Solve(qp)}) {
    ASSERT_TRUE(Succeeded(r)) << ToString(r.status) << " " << r.message;
    EXPECT_NEAR(r.objective, objective, tol * (1.0 + std::abs(objective)))
        << r.message << " x = " << r.x.transpose();
    EXPECT_LE(r.max_violation, tol) << r.message << " x = " << r.x.transpose();
    if (x_star) {
      EXPECT_LT((r.x - *x_star).lpNorm<Eigen::Infinity>(), 1e3 * tol) << r.message;
    }
    EXPECT_GT(r.seconds, 0.0);
  }
}

TEST(ReferenceSolversTest, ProjectionOntoTheNonnegativeOrthant) {
  // min ½‖x − a‖²  s.t. x ≥ 0  →  x = max(a, 0).
  const VectorX a = (VectorX(4) << 1.5, -2.0, 0.25, -0.1).finished();
  const VectorX x = a.cwiseMax(0.0);
  const DenseQp qp = MakeQp(MatrixX::Identity(4, 4), -a, MatrixX(0, 4), VectorX(0), true);
  ExpectBothSolve(qp, qp.Objective(x), &x, 1e-7);
}

TEST(ReferenceSolversTest, OneActiveLinearConstraint) {
  // min ½(x1² + x2²)  s.t. x1 + x2 ≥ 1, x ≥ 0  →  x = (½, ½), f = ¼.
  const VectorX x = VectorX::Constant(2, 0.5);
  const DenseQp qp = MakeQp(MatrixX::Identity(2, 2), VectorX::Zero(2), MatrixX::Ones(1, 2),
                            VectorX::Ones(1), true);
  ExpectBothSolve(qp, 0.25, &x, 1e-7);
}

TEST(ReferenceSolversTest, SingularHessianHasTheKnownOptimalValue) {
  // min ½(x1 + x2)² − 2(x1 + x2)  s.t. x1 + x2 ≤ 1, x ≥ 0: rank-1 H, optimal
  // set {x1 + x2 = 1}, f* = −1.5 (x not unique, so only f is compared).
  const DenseQp qp = MakeQp(MatrixX::Ones(2, 2), VectorX::Constant(2, -2.0), -MatrixX::Ones(1, 2),
                            -VectorX::Ones(1), true);
  ExpectBothSolve(qp, -1.5, nullptr, 1e-6);
}

TEST(ReferenceSolversTest, RandomStrictlyConvexQpWithPlantedSolution) {
  // H ≻ 0, free x, rows split into active (with λ > 0) and inactive ones;
  // c = Aᵀ_act λ − H x* makes x* the unique optimum (KKT).
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Index m = 8, k = 6;
  MatrixX B(m, m), A(k, m);
  for (Index i = 0; i < m * m; ++i) B.data()[i] = u(rng);
  for (Index i = 0; i < k * m; ++i) A.data()[i] = u(rng);
  const MatrixX H = B.transpose() * B + 0.5 * MatrixX::Identity(m, m);
  VectorX x(m), lambda = VectorX::Zero(k), b(k);
  for (Index i = 0; i < m; ++i) x(i) = u(rng);
  for (Index i = 0; i < k; ++i) {
    const bool active = i % 2 == 0;
    lambda(i) = active ? 0.5 + 0.5 * std::abs(u(rng)) : 0.0;
    b(i) = A.row(i).dot(x) - (active ? 0.0 : 0.3 + std::abs(u(rng)));
  }
  const VectorX c = A.transpose() * lambda - H * x;
  const DenseQp qp = MakeQp(H, c, A, b, false);
  ExpectBothSolve(qp, qp.Objective(x), &x, 1e-7);
}

TEST(ReferenceSolversTest, InfeasibleQpIsNeverReportedAsAFeasibleOptimum) {
  // x ≥ 0, x1 ≥ 1 and −x1 ≥ 0: empty feasible set.
  MatrixX A(2, 2);
  A << 1, 0, -1, 0;
  const DenseQp qp = MakeQp(MatrixX::Identity(2, 2), VectorX::Zero(2), A,
                            (VectorX(2) << 1.0, 0.0).finished(), true);
  IpoptQpSolver ipopt;
  DantzigQpSolver dantzig;
  const ReferenceResult ri = ipopt.Solve(qp);
  EXPECT_FALSE(Succeeded(ri)) << ri.message;
  const ReferenceResult rd = dantzig.Solve(qp);
  EXPECT_TRUE(!Succeeded(rd) || rd.max_violation > 1e-3) << rd.message;
}

TEST(ReferenceSolversTest, MalformedQpIsBadInput) {
  const DenseQp qp =
      MakeQp(MatrixX::Identity(3, 3), VectorX::Zero(2), MatrixX(0, 3), VectorX(0), true);
  EXPECT_NE(ValidateQp(qp), "");
  EXPECT_EQ(IpoptQpSolver().Solve(qp).status, ReferenceStatus::kBadInput);
  EXPECT_EQ(DantzigQpSolver().Solve(qp).status, ReferenceStatus::kBadInput);
}

TEST(ReferenceSolversTest, IpoptPrintsNothing) {
  IpoptQpSolver ipopt;
  const DenseQp qp = MakeQp(MatrixX::Identity(2, 2), VectorX::Zero(2), MatrixX::Ones(1, 2),
                            VectorX::Ones(1), true);
  ::testing::internal::CaptureStdout();
  const ReferenceResult r = ipopt.Solve(qp);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_TRUE(Succeeded(r));
  EXPECT_EQ(out, "");
}

/// Relative objective difference on the scale of the QP's terms at x.
double RelativeGap(const DenseQp& qp, const VectorX& x, double f1, double f2) {
  const double scale = 0.5 * std::abs(x.dot(qp.H * x)) + std::abs(qp.c.dot(x)) + 1e-300;
  return std::abs(f1 - f2) / scale;
}

TEST(ReferenceSolversTest, BothAgreeOnPhase1OfTheStandingQuadruped) {
  const DenseQp qp = contact::BuildPhase1Qp(synthetic::StandingQuadruped());
  IpoptQpSolver ipopt;
  DantzigQpSolver dantzig;
  const ReferenceResult ri = ipopt.Solve(qp), rd = dantzig.Solve(qp);
  ASSERT_TRUE(Succeeded(ri)) << ri.message;
  ASSERT_TRUE(Succeeded(rd)) << rd.message;
  EXPECT_GT(rd.regularization, 0.0) << "Phase I's H has rank <= 6";
  EXPECT_LT(RelativeGap(qp, ri.x, ri.objective, rd.objective), 1e-6);
  // Both carry the weight: Σ c_N = m g h (first n entries of z). The optimum
  // is flat (quadratic), so an objective error e moves z by about √e: an
  // interior-point answer is looser in z than in the objective.
  const double mgh = 13.6 * 9.81 * 0.001;
  EXPECT_NEAR(ri.x.head(4).sum(), mgh, 1e-3 * mgh);
  EXPECT_NEAR(rd.x.head(4).sum(), mgh, 1e-6 * mgh);
}

TEST(ReferenceSolversTest, BothAgreeOnRandomFeasiblePhase1Problems) {
  IpoptQpSolver ipopt;
  DantzigQpSolver dantzig;
  synthetic::RandomProblemParameters params;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    params.contacts = 1 + static_cast<Index>(seed % 6);
    const DenseQp qp = contact::BuildPhase1Qp(synthetic::RandomFeasibleProblem(params, seed));
    const ReferenceResult ri = ipopt.Solve(qp), rd = dantzig.Solve(qp);
    ASSERT_TRUE(Succeeded(ri)) << "seed " << seed << ": " << ri.message;
    ASSERT_TRUE(Succeeded(rd)) << "seed " << seed << ": " << rd.message;
    EXPECT_LT(RelativeGap(qp, ri.x, ri.objective, rd.objective), 1e-6) << "seed " << seed;
  }
}

}  // namespace
}  // namespace stance::reference
