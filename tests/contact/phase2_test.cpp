// Tests of Phase II (phase2.hpp): the nullspace identities of
// docs/contact-qp.md, KKT optimality, symmetry, determinism, continuity and
// the failure policy, for both methods (Newton on the generator form's dual,
// Lemke on the design note's LCP), and their agreement.
#include "stance/contact/phase2.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include <Eigen/SVD>
#include <random>

#include "stance/core/allocation_counter.hpp"
#include "contact_fixtures.hpp"
#include "stance/contact/qp_form.hpp"
#include "stance/synthetic/generators.hpp"

namespace stance::contact {
namespace {

constexpr double kGravity = 9.81;

struct Both {
  Phase1Result phase1;
  Phase2Result phase2;
};

Phase2Parameters With(Phase2Method method) {
  Phase2Parameters params;
  params.method = method;
  return params;
}

Both SolveBoth(const ContactProblem& p, Phase2Parameters params2 = {}) {
  Phase1Workspace ws1(p.nv(), p.contacts());
  Phase2Workspace ws2(p.nv(), p.contacts());
  Both b;
  Phase1Solver::Solve(p, {}, ws1, b.phase1);
  Phase2Solver::Solve(p, b.phase1, params2, ws2, b.phase2);
  return b;
}

TEST(ContactQpIdentities, TorquesAreAffineAlongTheNullspace) {
  // x(z* + P w) = x(z*) − (R_q P / h) w, and v⁺ does not change.
  std::mt19937 rng(4);
  const ContactProblem p = testing::RandomContactProblem(rng, 5, 9);
  const Both b = SolveBoth(p);
  ASSERT_EQ(b.phase1.status, PhaseStatus::kSolved);
  MatrixX P;
  const DenseQp qp = BuildPhase2Qp(p, b.phase1.z, b.phase1.x, {}, &P);
  ASSERT_EQ(P.cols(), 25 - 6);
  const Index n = p.contacts(), nq = p.nq();
  MatrixX R(p.nv(), 5 * n);
  R << p.N, p.S, -p.S, p.T, -p.T;
  EXPECT_LT((R.topRows(6) * P).cwiseAbs().maxCoeff(), 1e-12) << "P spans null(R_b)";
  EXPECT_LT((P.transpose() * P - MatrixX::Identity(P.cols(), P.cols())).cwiseAbs().maxCoeff(), 1e-12);
  std::normal_distribution<double> g(0.0, 1e-3);
  VectorX w(P.cols());
  for (Index i = 0; i < w.size(); ++i) w[i] = g(rng);
  // Torques for an arbitrary z from the dynamics' joint rows.
  auto torque = [&](const VectorX& z) {
    const MatrixX A = p.M.topLeftCorner(6, 6), B = p.M.topRightCorner(6, nq), C = p.M.bottomRightCorner(nq, nq);
    const VectorX pv = p.v.head(6) + A.llt().solve(p.h * (p.f.head(6) - B * p.qdd_des));
    const VectorX vb_plus = A.llt().solve(R.topRows(6) * z) + pv;
    return VectorX((B.transpose() * (vb_plus - p.v.head(6)) + p.h * C * p.qdd_des - R.bottomRows(nq) * z) / p.h -
                   p.f.tail(nq));
  };
  const VectorX z1 = b.phase1.z + P * w;
  const VectorX predicted = b.phase1.x - R.bottomRows(nq) * P * w / p.h;
  EXPECT_LT((torque(z1) - predicted).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((torque(b.phase1.z) - b.phase1.x).cwiseAbs().maxCoeff(), 1e-8);
}

class Phase2Methods : public ::testing::TestWithParam<Phase2Method> {
 protected:
  Phase2Parameters params() const { return With(GetParam()); }
};

TEST_P(Phase2Methods, SatisfiesKktConditionsOnRandomFeasibleProblems) {
  std::mt19937 rng(23);
  int newton_iterations = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Index n = 3 + trial % 8, nq = 3 * (1 + trial % 4);
    const ContactProblem p = testing::RandomContactProblem(rng, n, nq);
    const Both b = SolveBoth(p, params());
    ASSERT_EQ(b.phase1.status, PhaseStatus::kSolved) << "trial " << trial;
    ASSERT_EQ(b.phase2.status, PhaseStatus::kSolved)
        << "trial " << trial << ": failure " << ToString(b.phase2.failure) << " / "
        << lcp::ToString(b.phase2.lcp.status);
    if (GetParam() == Phase2Method::kLemke) {
      MatrixX P;
      const DenseQp qp = BuildPhase2Qp(p, b.phase1.z, b.phase1.x, params(), &P);
      const VectorX w = P.transpose() * (b.phase2.z - b.phase1.z);
      EXPECT_LT((b.phase1.z + P * w - b.phase2.z).cwiseAbs().maxCoeff(), 1e-9)
          << "z stays in z* + range(P)";
      EXPECT_LT(testing::KktResidual(qp, w, 1e-9), 1e-6) << "trial " << trial;
    } else {
      const DenseQp qp = BuildPhase2EdgeQp(p, b.phase1.z, b.phase1.x, params());
      ASSERT_EQ(b.phase2.beta.size(), 4 * n);
      EXPECT_LT(testing::KktResidual(qp, b.phase2.beta, 1e-9), 1e-6) << "trial " << trial;
      newton_iterations += b.phase2.lcp.pivots;
    }
    EXPECT_LE(b.phase2.torque_norm, b.phase1.x.norm() * (1 + 1e-9) + 1e-9) << "trial " << trial;
    // Same base motion as Phase I: the optimum of Phase I is kept.
    const DenseQp qp1 = BuildPhase1Qp(p, b.phase1.kappa);
    EXPECT_NEAR(qp1.Objective(b.phase2.z), b.phase1.objective, 1e-9 * (1 + std::abs(b.phase1.objective)));
    EXPECT_LT(qp1.MaxViolation(b.phase2.z), 1e-9);
  }
  if (GetParam() == Phase2Method::kNewton) {
    std::printf("Newton iterations from cold, mean over 100 problems: %.1f\n",
                newton_iterations / 100.0);
  }
}

TEST(Phase2, NewtonAndLemkeReachTheSameTorques) {
  // The methods differ only in the tie-break (ε‖β‖² or ε‖z‖², weight 1e-5
  // relative), so the least torques agree to about that.
  // Lemke's Phase II falls back on a few of these (its ε‖z‖² LCP is
  // degenerate); those are counted and must stay rare, the rest compared.
  std::mt19937 rng(41);
  double worst = 0.0;
  int lemke_fallbacks = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Index n = 2 + trial % 9, nq = 3 * (1 + trial % 4);
    const ContactProblem p = testing::RandomContactProblem(rng, n, nq);
    const Both newton = SolveBoth(p, With(Phase2Method::kNewton));
    const Both lemke = SolveBoth(p, With(Phase2Method::kLemke));
    ASSERT_EQ(newton.phase2.status, PhaseStatus::kSolved) << "trial " << trial;
    if (lemke.phase2.status != PhaseStatus::kSolved) {
      ++lemke_fallbacks;
      continue;
    }
    const double scale = 1.0 + newton.phase1.x.norm();
    const double gap = std::abs(newton.phase2.torque_norm - lemke.phase2.torque_norm) / scale;
    worst = std::max(worst, gap);
    EXPECT_LT(gap, 1e-3) << "trial " << trial;
    EXPECT_LT((newton.phase2.x - lemke.phase2.x).norm() / scale, 3e-2) << "trial " << trial;
  }
  EXPECT_LE(lemke_fallbacks, 5);
  std::printf("largest |‖x_newton‖ − ‖x_lemke‖| / (1 + ‖x*‖): %.2e; Lemke fallbacks %d of 100\n",
              worst, lemke_fallbacks);
}

TEST(Phase2, NewtonWarmStartNeedsFewIterations) {
  // Nearby problems, as in a control loop: from the previous tick's dual
  // point Newton finishes in a step or two; the first (cold) solve needs more.
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  Phase1Workspace ws1(18, 4);
  Phase2Workspace ws2(18, 4);
  Phase1Result r1;
  Phase2Result r2;
  int cold = -1, warm_max = 0;
  for (int tick = 0; tick < 200; ++tick) {
    Vector6 v = Vector6::Zero();
    v[4] = 0.002 * std::sin(0.05 * tick);
    const ContactProblem p = robot.Problem(v);
    Phase1Solver::Solve(p, {}, ws1, r1);
    Phase2Solver::Solve(p, r1, {}, ws2, r2);
    ASSERT_EQ(r2.status, PhaseStatus::kSolved) << "tick " << tick;
    if (tick == 0) {
      EXPECT_EQ(r2.lcp.warm_start, lcp::WarmStart::kNone);
      cold = r2.lcp.pivots;
    } else {
      EXPECT_EQ(r2.lcp.warm_start, lcp::WarmStart::kAccepted);
      warm_max = std::max(warm_max, r2.lcp.pivots);
    }
  }
  EXPECT_LE(warm_max, 3);
  std::printf("Newton iterations: cold %d, warm at most %d\n", cold, warm_max);
}

TEST(Phase2, NewtonWarmStartSpansTheBaseWrenchAtADegenerateOptimum) {
  // 64 sole contacts: at this tick the optimum loads only five pyramid edges,
  // fewer than the base wrench's six dimensions, so that piece of the dual
  // alone has no bounded maximum. The warm start completes it with the edges
  // nearest to turning on, and a re-solve of the same problem takes one or
  // two Newton iterations (the dual's ν is not unique there, so Phase I's
  // cold and warm answers can lead to different last optima). It took 8 when
  // the warm piece was the optimum's edges and those of the step before,
  // widened to whole contacts.
  synthetic::SwayParameters sway;
  sway.layout.points_per_foot = 16;
  const synthetic::StandingSequence sequence(sway);
  const ContactProblem p = sequence.Problem(980);
  Phase1Workspace ws1(p.nv(), p.contacts());
  Phase2Workspace ws2(p.nv(), p.contacts());
  Phase1Result r1;
  Phase2Result r2;
  Phase1Solver::Solve(p, {}, ws1, r1);
  Phase2Solver::Solve(p, r1, {}, ws2, r2);
  ASSERT_EQ(r2.status, PhaseStatus::kSolved);
  const double objective = r2.objective;
  EXPECT_LT((r2.beta.array() > 0.0).count(), 6) << "the optimum is no longer degenerate: pick another tick";
  for (int again = 0; again < 3; ++again) {
    Phase1Solver::Solve(p, {}, ws1, r1);
    Phase2Solver::Solve(p, r1, {}, ws2, r2);
    ASSERT_EQ(r2.status, PhaseStatus::kSolved);
    EXPECT_EQ(r2.lcp.warm_start, lcp::WarmStart::kAccepted);
    EXPECT_LE(r2.lcp.pivots, 2) << "Newton iterations of re-solve " << again;
    EXPECT_NEAR(r2.objective, objective, 1e-9 * objective);
  }
}

TEST_P(Phase2Methods, SymmetricStanceGetsSymmetricForcesAndAnalyticTorques) {
  // Point-foot quadruped at rest, feet at (±a, ±b): the least-torque
  // distribution carries a quarter of the weight on each foot, without
  // friction, and each leg's vertical joint holds m_leg g − W/4.
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  const ContactProblem p = robot.Problem();
  const Both b = SolveBoth(p, params());
  ASSERT_EQ(b.phase2.status, PhaseStatus::kSolved);
  const double weight = robot.TotalMass() * kGravity;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(b.phase2.z[i], weight * p.h / 4, 1e-6 * weight * p.h) << "foot " << i;
    for (int k = 1; k <= 4; ++k) EXPECT_NEAR(b.phase2.z[k * 4 + i], 0.0, 1e-8) << "friction " << i;
    EXPECT_NEAR(b.phase2.x[3 * i + 0], 0.0, 1e-4);
    EXPECT_NEAR(b.phase2.x[3 * i + 1], 0.0, 1e-4);
    EXPECT_NEAR(b.phase2.x[3 * i + 2], robot.leg_mass * kGravity - weight / 4, 1e-3);
  }
}

TEST_P(Phase2Methods, KeepsTheTrackedBaseMotionOfPhaseOne) {
  // With the tracking objective the optimal set is still z* + null(R_b) ∩ cone
  // (c = R_bᵀ(p − v_b,des⁺) lies in range(R_bᵀ)): Phase II changes the
  // distribution, not the base wrench, so the realized base motion and the
  // no-penetration rows stay those of Phase I.
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  Vector6 v_base = Vector6::Zero(), a_base = Vector6::Zero();
  v_base << 0.05, 0.0, 0.1, 0.02, 0.06, 0.0;
  a_base << 0.5, -0.3, 0.8, 1.0, -0.8, 0.2;
  ContactProblem p = robot.SwayingProblem(v_base, a_base);
  p.base_velocity_des = v_base + p.h * a_base;
  const Both b = SolveBoth(p, params());
  ASSERT_EQ(b.phase1.status, PhaseStatus::kSolved);
  ASSERT_EQ(b.phase2.status, PhaseStatus::kSolved);
  MatrixX R(p.nv(), 20);
  R << p.N, p.S, -p.S, p.T, -p.T;
  const Vector6 wrench1 = R.topRows(6) * b.phase1.z, wrench2 = R.topRows(6) * b.phase2.z;
  EXPECT_LT((wrench1 - wrench2).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + wrench1.cwiseAbs().maxCoeff()));
  EXPECT_LT((b.phase1.v_b_plus - p.base_velocity_des).norm(), 1e-9);
  EXPECT_LE(b.phase2.x.squaredNorm(), b.phase1.x.squaredNorm() * (1.0 + 1e-9));
}

TEST_P(Phase2Methods, IsDeterministicAndIndependentOfPhaseOneDistribution) {
  // Phase I's optimum is not unique; Phase II's is. Two different Phase I
  // distributions of the same problem (cold start, and warm start from a
  // different history) must give the same Phase II answer.
  std::mt19937 rng(31);
  const ContactProblem p = testing::RandomContactProblem(rng, 6, 12);
  const Both cold = SolveBoth(p, params());
  ASSERT_EQ(cold.phase2.status, PhaseStatus::kSolved);
  const Both again = SolveBoth(p, params());
  EXPECT_EQ(cold.phase2.x, again.phase2.x) << "bitwise repeatable";

  Phase1Workspace ws1(p.nv(), 6);
  Phase2Workspace ws2(p.nv(), 6);
  Phase1Result r1;
  Phase2Result r2;
  for (int k = 0; k < 5; ++k) {  // a different history
    ContactProblem other = p;
    other.v *= 1.0 + 0.5 * k;
    Phase1Solver::Solve(other, {}, ws1, r1);
    Phase2Solver::Solve(other, r1, params(), ws2, r2);
  }
  Phase1Solver::Solve(p, {}, ws1, r1);
  Phase2Solver::Solve(p, r1, params(), ws2, r2);
  ASSERT_EQ(r2.status, PhaseStatus::kSolved);
  EXPECT_LT((r2.x - cold.phase2.x).cwiseAbs().maxCoeff(), 1e-6 * (1 + cold.phase2.x.norm()));
  // Both are the unique optimum, each to its solver's accuracy (Newton's
  // dual gives up about log10(1/ρ) digits; see phase2.hpp).
  EXPECT_LT((r2.z - cold.phase2.z).cwiseAbs().maxCoeff(), 1e-8 * (1 + cold.phase2.z.cwiseAbs().maxCoeff()));
}

TEST_P(Phase2Methods, TorquesChangeSmoothlyWhereThoseOfPhaseOneJump) {
  // The point-foot quadruped stands still while its body circles over its
  // feet (the feet move on a 2 cm circle under the COM over a 2 s cycle): the
  // problem changes a little every tick. Phase II's torques follow it
  // smoothly. Phase I on the design note's LCP (dense form, warm-started as
  // in the controller) jumps whenever its basis stops being optimal and
  // Lemke lands on another of the equally optimal distributions. Phase I on
  // the factored form happens to keep one basis along this path, so its
  // torques are smooth here too; that is not a property of Phase I (any
  // vertex of the optimal set is an answer), only Phase II promises it.
  const testing::PointFootRobot base = testing::PointFootRobot::Quadruped();
  Phase1Workspace ws1(18, 4), ws_dense(18, 4);
  Phase2Workspace ws2(18, 4);
  Phase1Result r1, r_dense;
  Phase2Result r2;
  Phase1Parameters dense;
  dense.lcp_form = Phase1LcpForm::kDense;
  VectorX previous1, previous_dense, previous2;
  double max_jump1 = 0.0, max_jump_dense = 0.0, max_jump2 = 0.0;
  for (int tick = 0; tick < 1000; ++tick) {
    testing::PointFootRobot robot = base;
    const double phase = 2 * M_PI * 0.001 * tick / 2.0;
    for (auto& foot : robot.feet) {
      foot.x() += 0.02 * std::cos(phase);
      foot.y() += 0.02 * std::sin(phase);
    }
    const ContactProblem p = robot.Problem();
    Phase1Solver::Solve(p, {}, ws1, r1);
    Phase1Solver::Solve(p, dense, ws_dense, r_dense);
    Phase2Solver::Solve(p, r1, params(), ws2, r2);
    ASSERT_EQ(r_dense.status, PhaseStatus::kSolved) << "tick " << tick;
    ASSERT_EQ(r2.status, PhaseStatus::kSolved) << "tick " << tick;
    if (tick > 0) {
      max_jump1 = std::max(max_jump1, (r1.x - previous1).cwiseAbs().maxCoeff());
      max_jump_dense = std::max(max_jump_dense, (r_dense.x - previous_dense).cwiseAbs().maxCoeff());
      max_jump2 = std::max(max_jump2, (r2.x - previous2).cwiseAbs().maxCoeff());
    }
    previous1 = r1.x;
    previous_dense = r_dense.x;
    previous2 = r2.x;
  }
  // Statics: a 0.06 mm shift per tick moves ~0.1 % of the weight (~0.02 N).
  EXPECT_LT(max_jump2, 0.2);
  EXPECT_GT(max_jump_dense, 10 * max_jump2);
  std::printf("largest torque step [N·m]: Phase II (%s) %.4f, Phase I factored %.4f, Phase I dense %.4f\n",
              ToString(GetParam()), max_jump2, max_jump1, max_jump_dense);
  RecordProperty("phase1_max_torque_step", std::to_string(max_jump1));
  RecordProperty("phase1_dense_max_torque_step", std::to_string(max_jump_dense));
  RecordProperty(std::string("phase2_max_torque_step_") + ToString(GetParam()),
                 std::to_string(max_jump2));
}

TEST_P(Phase2Methods, FailureFallsBackToPhaseOneSolution) {
  const ContactProblem p = testing::PointFootRobot::Quadruped().Problem();
  Phase2Parameters starved = params();
  starved.lemke.max_pivots = 1;
  starved.max_newton_iterations = 0;
  starved.warm_start = false;
  const Both b = SolveBoth(p, starved);
  ASSERT_EQ(b.phase1.status, PhaseStatus::kSolved);
  EXPECT_EQ(b.phase2.status, PhaseStatus::kFallback);
  EXPECT_EQ(b.phase2.failure, PhaseStatus::kSolverFailure);
  EXPECT_EQ(b.phase2.lcp.status, lcp::LcpStatus::kPivotCap);
  EXPECT_EQ(b.phase2.x, b.phase1.x) << "Phase I's torques, not zeros";
  EXPECT_GT(b.phase2.x.norm(), 1.0);
  EXPECT_TRUE(b.phase2.x.allFinite());
}

TEST_P(Phase2Methods, RefusesAFailedPhaseOneResult) {
  const ContactProblem p = testing::PointFootRobot::Quadruped().Problem();
  Phase1Result failed;
  failed.status = PhaseStatus::kSolverFailure;
  failed.z = VectorX::Zero(20);
  failed.x = VectorX::Zero(12);
  Phase2Workspace ws(18, 4);
  Phase2Result r;
  Phase2Solver::Solve(p, failed, params(), ws, r);
  EXPECT_EQ(r.status, PhaseStatus::kBadInput);
}

TEST_P(Phase2Methods, SingleContactHasOnlyTheOppositeFrictionPairsInItsNullspace) {
  testing::PointFootRobot robot;
  robot.feet = {Vector3(0, 0, -0.4)};
  const ContactProblem p = robot.Problem();
  const Both b = SolveBoth(p, params());
  ASSERT_EQ(b.phase2.status, PhaseStatus::kSolved);
  EXPECT_EQ(b.phase2.nullspace_dim, 2) << "5 impulse entries, rank-3 base map";
  EXPECT_NEAR(b.phase2.z[0], robot.TotalMass() * kGravity * p.h, 1e-9);
  EXPECT_NEAR(b.phase2.z.tail(4).sum(), 0.0, 1e-9) << "the ε term removes cancelling friction";
}

TEST_P(Phase2Methods, SolveDoesNotAllocateAtConstantContactCount) {
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  Phase1Workspace ws1(18, 4);
  Phase2Workspace ws2(18, 4);
  Phase1Result r1;
  Phase2Result r2;
  std::vector<ContactProblem> ticks;
  for (int k = 0; k < 20; ++k) {
    Vector6 v = Vector6::Zero();
    v[4] = 0.01 * k;
    ticks.push_back(robot.Problem(v));
  }
  Phase1Solver::Solve(ticks[0], {}, ws1, r1);
  Phase2Solver::Solve(ticks[0], r1, params(), ws2, r2);
  std::size_t allocations = 0;
  {
    CountAllocations count;
    for (const auto& p : ticks) {
      Phase1Solver::Solve(p, {}, ws1, r1);
      Phase2Solver::Solve(p, r1, params(), ws2, r2);
    }
    allocations = count.count();
  }
  EXPECT_EQ(r2.status, PhaseStatus::kSolved);
  EXPECT_EQ(allocations, 0u);
}

INSTANTIATE_TEST_SUITE_P(Phase2, Phase2Methods,
                         ::testing::Values(Phase2Method::kNewton, Phase2Method::kLemke),
                         [](const ::testing::TestParamInfo<Phase2Method>& info) {
                           return std::string(ToString(info.param));
                         });

}  // namespace
}  // namespace stance::contact
