// Tests of Phase I (phase1.hpp) and of the identities marked (check) in
// docs/contact-qp.md that Phase I relies on.
#include "stance/contact/phase1.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <random>

#include "stance/core/allocation_counter.hpp"
#include "contact_fixtures.hpp"
#include "stance/contact/contact_json.hpp"
#include "stance/contact/qp_form.hpp"
#include "stance/synthetic/generators.hpp"

namespace stance::contact {
namespace {

constexpr double kGravity = 9.81;

Phase1Result SolvePhase1(const ContactProblem& p, Phase1Workspace* ws = nullptr, Phase1Parameters params = {}) {
  Phase1Workspace own(p.nv(), std::max<Index>(p.contacts(), 1));
  Phase1Result r;
  Phase1Solver::Solve(p, params, ws ? *ws : own, r);
  return r;
}

MatrixX RMatrix(const ContactProblem& p) {
  const Index n = p.contacts();
  MatrixX R(p.nv(), 5 * n);
  R << p.N, p.S, -p.S, p.T, -p.T;
  return R;
}

TEST(ContactQpIdentities, SchurReductionEqualsPaperFormOfZ) {
  // Z = ([D E] − E F⁻¹ [Eᵀ F]) R  with M⁻¹ = [D E; Eᵀ F]  equals  A⁻¹ R_b.
  std::mt19937 rng(1);
  const ContactProblem p = testing::RandomContactProblem(rng, 4, 12);
  const MatrixX Minv = p.M.inverse();
  const MatrixX D = Minv.topLeftCorner(6, 6), E = Minv.topRightCorner(6, 12), F = Minv.bottomRightCorner(12, 12);
  MatrixX DE(6, 18), EtF(12, 18);
  DE << D, E;
  EtF << E.transpose(), F;
  const MatrixX R = RMatrix(p);
  const MatrixX paper = (DE - E * F.inverse() * EtF) * R;
  const MatrixX ours = p.M.topLeftCorner(6, 6).llt().solve(R.topRows(6));
  EXPECT_LT((paper - ours).cwiseAbs().maxCoeff(), 1e-9 * (1 + ours.cwiseAbs().maxCoeff()));
}

TEST(ContactQpIdentities, TorqueFormulaSatisfiesTheDynamicsAndEqualsPaperForm) {
  std::mt19937 rng(2);
  const ContactProblem p = testing::RandomContactProblem(rng, 4, 12);
  const Index nq = 12;
  const double h = p.h;
  const MatrixX R = RMatrix(p);
  std::uniform_real_distribution<double> u(0.0, 0.01);
  VectorX z(20);
  for (Index i = 0; i < 20; ++i) z[i] = u(rng);
  const MatrixX A = p.M.topLeftCorner(6, 6), B = p.M.topRightCorner(6, nq), C = p.M.bottomRightCorner(nq, nq);
  const VectorX vq_plus = p.v.tail(nq) + h * p.qdd_des;
  const VectorX pv = p.v.head(6) + A.llt().solve(h * (p.f.head(6) - B * p.qdd_des));
  const VectorX vb_plus = A.llt().solve(R.topRows(6)) * z + pv;
  const VectorX x = (B.transpose() * (vb_plus - p.v.head(6)) + h * C * p.qdd_des - R.bottomRows(nq) * z) / h -
                    p.f.tail(nq);
  // M (v⁺ − v) = R z + h (f + [0; x])
  VectorX v_plus(18), force(18);
  v_plus << vb_plus, vq_plus;
  force << VectorX::Zero(6), x;
  const VectorX lhs = p.M * (v_plus - p.v), rhs = R * z + h * (p.f + force);
  EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-10);
  // Paper: x = F⁻¹ (v_q⁺ − k − [Eᵀ F] R z) / h with k = v_q + h [Eᵀ F] f.
  const MatrixX Minv = p.M.inverse();
  const MatrixX EtF = Minv.bottomRows(nq);
  const MatrixX F = Minv.bottomRightCorner(nq, nq);
  const VectorX k = p.v.tail(nq) + h * EtF * p.f;
  const VectorX paper = F.inverse() * (vq_plus - k - EtF * R * z) / h;
  EXPECT_LT((paper - x).cwiseAbs().maxCoeff(), 1e-6 * (1 + x.cwiseAbs().maxCoeff()));
}

TEST(ContactQpIdentities, HessianIsPsdWithRankAtMostSixAndNullspaceOfRb) {
  std::mt19937 rng(3);
  for (Index n : {1, 2, 4, 8}) {
    const ContactProblem p = testing::RandomContactProblem(rng, std::max<Index>(n, 3), 12);
    const DenseQp qp = BuildPhase1Qp(p);
    Eigen::SelfAdjointEigenSolver<MatrixX> eig(qp.H);
    const double top = eig.eigenvalues().maxCoeff();
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12 * top);
    Index rank = 0;
    for (Index i = 0; i < qp.H.rows(); ++i) rank += eig.eigenvalues()[i] > 1e-10 * top;
    EXPECT_LE(rank, 6);
    // null(G) = null(R_b): same rank, and G annihilates a basis of null(R_b).
    const MatrixX Rb = RMatrix(p).topRows(6);
    Eigen::JacobiSVD<MatrixX> svd(Rb, Eigen::ComputeFullV);
    const Index rb_rank = svd.rank();
    EXPECT_EQ(rank, rb_rank);
    const MatrixX P = svd.matrixV().rightCols(Rb.cols() - rb_rank);
    EXPECT_LT((qp.H * P).cwiseAbs().maxCoeff(), 1e-10 * top);
  }
}

TEST(Phase1, BodyAtRestOnFourContactsCarriesItsWeight) {
  // A rigid body without joints (nv = 6) resting on four points.
  ContactProblem p;
  p.h = 0.001;
  const double mass = 12.0;
  p.M = MatrixX::Zero(6, 6);
  p.M.diagonal() << 0.3, 0.5, 0.6, mass, mass, mass;
  p.f = VectorX::Zero(6);
  p.f[5] = -mass * kGravity;
  p.v = VectorX::Zero(6);
  p.qdd_des.resize(0);
  p.N.resize(6, 4), p.S.resize(6, 4), p.T.resize(6, 4);
  int i = 0;
  for (double x : {0.3, -0.3})
    for (double y : {0.2, -0.2}) {
      const Vector3 r(x, y, -0.1);
      // Point velocity = v + ω × r: column for direction d is [r × d; d].
      p.N.col(i) << r.cross(Vector3::UnitZ()), Vector3::UnitZ();
      p.S.col(i) << r.cross(Vector3::UnitX()), Vector3::UnitX();
      p.T.col(i) << r.cross(Vector3::UnitY()), Vector3::UnitY();
      ++i;
    }
  p.mu = VectorX::Constant(4, 0.5);
  const Phase1Result r = SolvePhase1(p);
  ASSERT_EQ(r.status, PhaseStatus::kSolved) << ToString(r.status);
  EXPECT_NEAR(r.z.head(4).sum(), mass * kGravity * p.h, 1e-9);
  EXPECT_LT(r.v_b_plus.norm(), 1e-9) << "the body stays at rest";
  EXPECT_EQ(r.x.size(), 0);
}

TEST(Phase1, PointFootQuadrupedAtRestCarriesItsWeightWithoutFriction) {
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  const ContactProblem p = robot.Problem();
  const Phase1Result r = SolvePhase1(p);
  ASSERT_EQ(r.status, PhaseStatus::kSolved);
  EXPECT_NEAR(r.z.head(4).sum(), robot.TotalMass() * kGravity * p.h, 1e-9);
  EXPECT_LT(r.v_b_plus.norm(), 1e-9);
  // Net tangential impulse vanishes (no sliding to resist).
  EXPECT_NEAR((r.z.segment(4, 4) - r.z.segment(8, 4)).sum(), 0.0, 1e-9);
  EXPECT_NEAR((r.z.segment(12, 4) - r.z.segment(16, 4)).sum(), 0.0, 1e-9);
}

TEST(Phase1, SlidingContactsGetFrictionOnTheConeBoundaryOpposingTheSlip) {
  // A base sliding along +x at 1 m/s on μ = 0.2: one step cannot stop it, so
  // maximum dissipation puts every contact's friction on the boundary, along −x.
  testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  robot.mu = 0.2;
  Vector6 v_base = Vector6::Zero();
  v_base[3] = 1.0;
  ContactProblem p = robot.Problem(v_base);
  p.v.tail(12).setZero();
  const Phase1Result r = SolvePhase1(p);
  ASSERT_EQ(r.status, PhaseStatus::kSolved);
  const VectorX cN = r.z.head(4), sPlus = r.z.segment(4, 4), sMinus = r.z.segment(8, 4);
  const VectorX tPlus = r.z.segment(12, 4), tMinus = r.z.segment(16, 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(sMinus[i] - sPlus[i], robot.mu * cN[i], 1e-9) << "contact " << i;
    EXPECT_NEAR(tPlus[i] - tMinus[i], 0.0, 1e-9) << "contact " << i;
  }
  EXPECT_NEAR(cN.sum(), robot.TotalMass() * kGravity * p.h, 1e-9);
  EXPECT_NEAR(r.v_b_plus[3], 1.0 - robot.mu * kGravity * p.h, 1e-9) << "decelerates by μ g h";
}

/// The paper's objective is the tracking one with the zero-momentum target
/// v_b,des⁺ = −A⁻¹ B v_q⁺ (docs/contact-qp.md, "Tracking form").
Vector6 ZeroMomentumBaseVelocity(const ContactProblem& p) {
  const Index nq = p.nq();
  const VectorX vq_plus = p.v.tail(nq) + p.h * p.qdd_des;
  return -p.M.topLeftCorner<6, 6>().llt().solve(p.M.topRightCorner(6, nq) * vq_plus);
}

TEST(ContactQpIdentities, TrackingObjectiveIsTheInertiaWeightedDeviationFromTheTarget) {
  // ½ zᵀGz + cᵀz with c = R_bᵀ(p − v_b,des⁺) equals
  // ½‖v_b⁺(z) − v_b,des⁺‖²_A − ½‖p − v_b,des⁺‖²_A for every z, v_b⁺ = A⁻¹R_b z + p.
  std::mt19937 rng(31);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ContactProblem p = testing::RandomContactProblem(rng, 3 + trial % 5, 6 + trial % 7);
    p.base_velocity_des = Vector6::NullaryExpr([&] { return 0.1 * g(rng); });
    const DenseQp qp = BuildPhase1Qp(p, -1.0, Phase1Objective::kTracking);
    const Matrix6 A = p.M.topLeftCorner<6, 6>();
    const Index nq = p.nq();
    const Vector6 base_free =
        p.v.head<6>() + A.llt().solve(p.h * (p.f.head<6>() - p.M.topRightCorner(6, nq) * p.qdd_des));
    const VectorX z = VectorX::NullaryExpr(qp.variables(), [&] { return 0.01 * std::abs(g(rng)); });
    const Vector6 v_plus = A.llt().solve(RMatrix(p).topRows(6) * z) + base_free;
    const Vector6 e = v_plus - p.base_velocity_des, e0 = base_free - p.base_velocity_des;
    const double expected = 0.5 * e.dot(A * e) - 0.5 * e0.dot(A * e0);
    EXPECT_NEAR(qp.Objective(z), expected, 1e-9 * (1.0 + std::abs(expected))) << "trial " << trial;
  }
}

TEST(Phase1, TrackingTheZeroMomentumTargetIsThePapersObjective) {
  std::mt19937 rng(32);
  for (int trial = 0; trial < 20; ++trial) {
    ContactProblem p = testing::RandomContactProblem(rng, 3 + trial % 6, 3 * (1 + trial % 4));
    Phase1Parameters paper;
    paper.objective = Phase1Objective::kPaper;
    paper.limit_normal_impulse = false;  // the tracking form never adds it
    const Phase1Result a = SolvePhase1(p, nullptr, paper);
    p.base_velocity_des = ZeroMomentumBaseVelocity(p);
    Phase1Parameters tracking;
    tracking.objective = Phase1Objective::kTracking;
    const Phase1Result b = SolvePhase1(p, nullptr, tracking);
    ASSERT_EQ(a.status, PhaseStatus::kSolved) << "trial " << trial;
    ASSERT_EQ(b.status, PhaseStatus::kSolved) << "trial " << trial;
    // The optimal base wrench, hence v_b⁺, is unique; so are the torques up to
    // the nullspace, which the base velocity does not see.
    EXPECT_LT((a.v_b_plus - b.v_b_plus).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    EXPECT_EQ(b.kappa, 0.0) << "no κ row with a base target";
  }
}

TEST(Phase1, TrackingRealizesAnAchievableBaseMotionThatThePaperBrakes) {
  // The base sways (v, a) over sticking feet; the legs move to keep the feet
  // still. Tracking v_b,des⁺ = v + h a realizes it exactly; the paper's
  // objective predicts the base braked and the feet sliding under it.
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  Vector6 v_base = Vector6::Zero(), a_base = Vector6::Zero();
  v_base[4] = 0.06;   // 6 cm/s along y
  a_base[4] = -0.8;   // m/s², well inside μ g = 7.8 m/s²
  a_base[2] = 0.5;    // rad/s² of yaw
  ContactProblem p = robot.SwayingProblem(v_base, a_base);
  p.base_velocity_des = v_base + p.h * a_base;
  const Phase1Result tracked = SolvePhase1(p);
  ASSERT_EQ(tracked.status, PhaseStatus::kSolved);
  EXPECT_LT((tracked.v_b_plus - p.base_velocity_des).norm(), 1e-9);
  Phase1Parameters paper;
  paper.objective = Phase1Objective::kPaper;
  const Phase1Result braked = SolvePhase1(p, nullptr, paper);
  ASSERT_EQ(braked.status, PhaseStatus::kSolved);
  EXPECT_GT((braked.v_b_plus - p.base_velocity_des).norm(), 0.1 * v_base.norm())
      << "the paper's objective brakes the base";
}

TEST(Phase1, TrackingBeyondTheFrictionConePredictsSlippingOnTheCone) {
  // Asked for 6 m/s² sideways on μ = 0.2 (μ g ≈ 2 m/s²): the loaded feet's
  // friction saturates on the cone, the base falls short of its target, and
  // the feet are predicted to slip against their friction (the legs move as
  // if the base followed). Pushing down harder buys some friction at the cost
  // of vertical tracking, so the base gets somewhat more than μ g h.
  testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  robot.mu = 0.2;
  Vector6 a_base = Vector6::Zero();
  a_base[4] = 6.0;
  ContactProblem p = robot.SwayingProblem(Vector6::Zero(), a_base);
  p.base_velocity_des = p.h * a_base;
  const Phase1Result r = SolvePhase1(p);
  ASSERT_EQ(r.status, PhaseStatus::kSolved);
  EXPECT_LE(r.max_violation, 1e-9);
  const Index n = 4;
  const VectorX vq_plus = p.v.tail(12) + p.h * p.qdd_des;
  double friction_y = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double tangential = r.z[n + i] + r.z[2 * n + i] + r.z[3 * n + i] + r.z[4 * n + i];
    if (r.z[i] > 1e-6) {
      EXPECT_NEAR(tangential, robot.mu * r.z[i], 1e-9) << "contact " << i << " on the cone";
    }
    const double slip_y = p.T.col(i).head<6>().dot(r.v_b_plus) + p.T.col(i).tail(12).dot(vq_plus);
    EXPECT_LT(slip_y, -1e-4) << "contact " << i << " slips toward −y";
    friction_y += r.z[3 * n + i] - r.z[4 * n + i];
  }
  EXPECT_GT(friction_y, 0.0) << "friction pushes the robot along +y, against the slip";
  EXPECT_LT(r.v_b_plus[4], 0.6 * p.base_velocity_des[4]) << "the cone cannot deliver the target";
  EXPECT_GT(r.v_b_plus[4], robot.mu * kGravity * p.h * 0.99);
}

TEST(Phase1, FallsBackToTheDenseFormWhereTheFactoredPivotsFail) {
  // A tick of our quadruped trotting at 0.2 m/s while turning at 0.2 rad/s
  // (stance-stand, 17 significant digits): the factored form's pivots lost
  // accuracy (numerical failure) and the dense form solved the same QP. Since
  // the retry with a narrower tie band (lcp::kNarrowTieFactor) the factored
  // form solves it itself; either way the answer is the dense form's optimum.
  const ContactProblem p = ReadContactProblemFile(std::string(STANCE_SOURCE_DIR) +
                                                  "/tests/data/contact/trot_turn_factored_failure.json");
  Phase1Parameters no_fallback;
  no_fallback.dense_fallback = false;
  no_fallback.warm_start = false;
  const Phase1Result factored = SolvePhase1(p, nullptr, no_fallback);
  Phase1Parameters dense = no_fallback;
  dense.lcp_form = Phase1LcpForm::kDense;
  const Phase1Result reference = SolvePhase1(p, nullptr, dense);
  ASSERT_EQ(reference.status, PhaseStatus::kSolved);
  Phase1Parameters with_fallback = no_fallback;
  with_fallback.dense_fallback = true;
  const Phase1Result r = SolvePhase1(p, nullptr, with_fallback);
  ASSERT_EQ(r.status, PhaseStatus::kSolved);
  if (factored.status == PhaseStatus::kSolved) {
    EXPECT_EQ(r.lcp_form, Phase1LcpForm::kFactored);
  } else {
    EXPECT_EQ(r.lcp_form, Phase1LcpForm::kDense);
    EXPECT_EQ(r.factored_failure, factored.lcp.status);
  }
  EXPECT_LT((r.v_b_plus - reference.v_b_plus).cwiseAbs().maxCoeff(), 1e-9);
  // Record what this build's factored pivots do on that tick.
  std::printf("factored alone: %s (%s)\n", ToString(factored.status), lcp::ToString(factored.lcp.status));
}

TEST(Phase1, ColdSolveRetriesWithANarrowerTieBandWhereTheLexicographicRuleFails) {
  // A tick of our quadruped crawling in place (stance-paper --scenario
  // three_legs --phase1 lemke-cold, t = 3.405 s, four feet): from scratch,
  // both forms end in a basis that does not verify with the default tie band;
  // the retry with a 100× narrower band (kNarrowTieFactor) solves it.
  const ContactProblem p = ReadContactProblemFile(std::string(STANCE_SOURCE_DIR) +
                                                  "/tests/data/contact/crawl_cold_tie_failure.json");
  Phase1Parameters cold;
  cold.warm_start = false;
  cold.dense_fallback = false;
  cold.limit_normal_impulse = false;
  double objective[2];
  for (const Phase1LcpForm form : {Phase1LcpForm::kFactored, Phase1LcpForm::kDense}) {
    cold.lcp_form = form;
    const Phase1Result r = SolvePhase1(p, nullptr, cold);
    ASSERT_EQ(r.status, PhaseStatus::kSolved) << ToString(form) << ": " << lcp::ToString(r.lcp.status);
    EXPECT_TRUE(r.lcp.narrowed_ties) << ToString(form) << ": the default band solved it";
    const DenseQp qp = BuildPhase1Qp(p, -1.0, cold.objective);
    EXPECT_LT(testing::KktResidual(qp, r.z, 1e-9), 1e-7) << ToString(form);
    objective[static_cast<int>(form)] = r.objective;
  }
  EXPECT_NEAR(objective[0], objective[1], 1e-9 * (1.0 + std::abs(objective[1])));
}

TEST(Phase1, SatisfiesKktConditionsOnRandomFeasibleProblems) {
  std::mt19937 rng(17);
  int checked = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const Index n = 3 + trial % 10, nq = 3 * (1 + trial % 4);
    const ContactProblem p = testing::RandomContactProblem(rng, n, nq);
    const Phase1Result r = SolvePhase1(p);
    ASSERT_EQ(r.status, PhaseStatus::kSolved) << "trial " << trial << ": " << ToString(r.status)
                                              << " / " << lcp::ToString(r.lcp.status);
    const DenseQp qp = BuildPhase1Qp(p, r.kappa);
    EXPECT_GE(r.kappa, 0.0);
    EXPECT_LT(testing::KktResidual(qp, r.z, 1e-9), 1e-7) << "trial " << trial;
    EXPECT_NEAR(qp.Objective(r.z), r.objective, 1e-9 * (1 + std::abs(r.objective)));
    ++checked;
  }
  EXPECT_EQ(checked, 120);
}

TEST(Phase1, FactoredAndDenseFormsReachTheSameOptimum) {
  // The two LCP forms (phase1.hpp) solve the same QP: equal objectives and
  // base velocities (v⁺ is unique), both KKT points of the design note's QP,
  // with and without the κ row; the factored form's z has its opposite
  // friction components netted.
  std::mt19937 rng(29);
  for (int trial = 0; trial < 120; ++trial) {
    const Index n = 1 + trial % 16, nq = 3 * (1 + trial % 4);
    const ContactProblem p = testing::RandomContactProblem(rng, n, nq);
    Phase1Parameters factored, dense;
    dense.lcp_form = Phase1LcpForm::kDense;
    factored.limit_normal_impulse = dense.limit_normal_impulse = trial % 3 != 0;
    const Phase1Result a = SolvePhase1(p, nullptr, factored);
    const Phase1Result b = SolvePhase1(p, nullptr, dense);
    ASSERT_EQ(a.status, PhaseStatus::kSolved) << "trial " << trial << ": " << lcp::ToString(a.lcp.status);
    ASSERT_EQ(b.status, PhaseStatus::kSolved) << "trial " << trial << ": " << lcp::ToString(b.lcp.status);
    EXPECT_NEAR(a.kappa, b.kappa, 1e-9 * (1 + b.kappa)) << "trial " << trial;
    EXPECT_NEAR(a.objective, b.objective, 1e-9 * (1 + std::abs(b.objective))) << "trial " << trial;
    EXPECT_LT((a.v_b_plus - b.v_b_plus).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    const DenseQp qp = BuildPhase1Qp(p, factored.limit_normal_impulse ? a.kappa : -1.0);
    EXPECT_LT(testing::KktResidual(qp, a.z, 1e-9), 1e-7) << "trial " << trial;
    for (Index i = 0; i < n; ++i) {
      EXPECT_TRUE(a.z[n + i] == 0.0 || a.z[2 * n + i] == 0.0) << "trial " << trial;
      EXPECT_TRUE(a.z[3 * n + i] == 0.0 || a.z[4 * n + i] == 0.0) << "trial " << trial;
    }
  }
}

TEST(Phase1, SolvesEveryTickOfTheBenchSwaySequenceWarmAndCold) {
  // stance-bench's quadruped_sway sequence, whole. Tick 1049 once ended on a
  // false ray in the factored form: z₀ missed a ratio-test tie by rounding,
  // stayed basic at 6e-15 and its column turned to noise
  // (LowRankPivoting::ArtificialIsNegligible).
  synthetic::SwayParameters sway;
  sway.ticks = 10000;
  const synthetic::StandingSequence sequence(sway);
  Phase1Workspace warm_ws(18, 4), cold_ws(18, 4);
  Phase1Parameters cold;
  cold.warm_start = false;
  Phase1Result warm_result, cold_result;
  int zero_pivot_ticks = 0;
  for (Index k = 0; k < sway.ticks; ++k) {
    const ContactProblem p = sequence.Problem(k);
    Phase1Solver::Solve(p, {}, warm_ws, warm_result);
    Phase1Solver::Solve(p, cold, cold_ws, cold_result);
    ASSERT_EQ(warm_result.status, PhaseStatus::kSolved) << "tick " << k << ": " << lcp::ToString(warm_result.lcp.status);
    ASSERT_EQ(cold_result.status, PhaseStatus::kSolved) << "tick " << k << ": " << lcp::ToString(cold_result.lcp.status);
    ASSERT_NEAR(warm_result.objective, cold_result.objective, 1e-9 * (1 + std::abs(cold_result.objective)))
        << "tick " << k;
    zero_pivot_ticks += warm_result.lcp.pivots == 0;
  }
  EXPECT_GT(zero_pivot_ticks, sway.ticks * 9 / 10) << "the previous basis mostly still solves the next tick";
}

TEST(Phase1, WarmStartAgreesWithColdStartOnNearbyTicks) {
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  Phase1Workspace warm_ws(18, 4);
  int warm_pivots = 0, cold_pivots = 0, accepted = 0;
  for (int tick = 0; tick < 50; ++tick) {
    Vector6 v_base = Vector6::Zero();
    v_base[4] = 0.02 * std::sin(0.1 * tick);  // slow sideways sway
    const ContactProblem p = robot.Problem(v_base);
    Phase1Result warm;
    Phase1Solver::Solve(p, {}, warm_ws, warm);
    Phase1Parameters cold_params;
    cold_params.warm_start = false;
    const Phase1Result cold = SolvePhase1(p, nullptr, cold_params);
    ASSERT_EQ(warm.status, PhaseStatus::kSolved);
    ASSERT_EQ(cold.status, PhaseStatus::kSolved);
    EXPECT_NEAR(warm.objective, cold.objective, 1e-12 + 1e-9 * std::abs(cold.objective));
    EXPECT_LT((warm.v_b_plus - cold.v_b_plus).norm(), 1e-9) << "v⁺ is unique";
    if (tick > 0) {
      warm_pivots += warm.lcp.pivots + warm.frictionless.pivots;
      cold_pivots += cold.lcp.pivots + cold.frictionless.pivots;
      accepted += warm.lcp.warm_start == lcp::WarmStart::kAccepted;
    }
  }
  EXPECT_GE(accepted, 40) << "the basis is refused only when its transform is ill-conditioned";
  EXPECT_LT(warm_pivots, cold_pivots / 4) << "the previous basis is close to the next tick's";
  RecordProperty("warm_pivots", warm_pivots);
  RecordProperty("cold_pivots", cold_pivots);
}

TEST(Phase1, ReportsInfeasibleProblemAsSolverFailureWithZeroTorques) {
  // A contact moved only by a joint (no base component), driven into the
  // ground faster than any impulse can stop it within the prescribed motion.
  testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  ContactProblem p = robot.Problem();
  p.N.col(0).head(6).setZero();
  p.S.col(0).head(6).setZero();
  p.T.col(0).head(6).setZero();
  p.qdd_des[2] = -100.0;  // leg 0 z-joint accelerates down; its normal velocity is prescribed
  const Phase1Result r = SolvePhase1(p);
  EXPECT_EQ(r.status, PhaseStatus::kSolverFailure);
  EXPECT_EQ(r.frictionless.status, lcp::LcpStatus::kRayTermination) << "the κ problem fails first";
  EXPECT_TRUE(r.x.isZero());
  EXPECT_EQ(r.x.size(), 12);
}

TEST(Phase1, RejectsMalformedProblemsAndSingularInertia) {
  const ContactProblem good = testing::PointFootRobot::Quadruped().Problem();
  ContactProblem p = good;
  p.M(0, 1) = std::nan("");
  EXPECT_EQ(SolvePhase1(p).status, PhaseStatus::kBadInput);
  EXPECT_NE(Validate(p).find("M"), std::string::npos);
  p = good;
  p.mu[2] = -0.1;
  EXPECT_EQ(SolvePhase1(p).status, PhaseStatus::kBadInput);
  EXPECT_EQ(Validate(p).rfind("mu[2]", 0), 0u) << Validate(p);
  p = good;
  p.S.resize(18, 3);
  EXPECT_EQ(Validate(p), "S: expected 18 x 4, got 18 x 3");
  p = good;
  p.M.topLeftCorner(3, 3).setZero();
  EXPECT_EQ(SolvePhase1(p).status, PhaseStatus::kSingularInertia);
  EXPECT_EQ(Validate(good), "");
}

TEST(Phase1, SolveDoesNotAllocateAtConstantContactCount) {
  const testing::PointFootRobot robot = testing::PointFootRobot::Quadruped();
  Phase1Workspace ws(18, 4);
  Phase1Result r;
  std::vector<ContactProblem> ticks;
  for (int k = 0; k < 20; ++k) {
    Vector6 v = Vector6::Zero();
    v[4] = 0.01 * k;
    ticks.push_back(robot.Problem(v));
  }
  Phase1Solver::Solve(ticks[0], {}, ws, r);  // sizes the result once
  std::size_t allocations = 0;
  {
    CountAllocations count;
    for (const auto& p : ticks) Phase1Solver::Solve(p, {}, ws, r);
    allocations = count.count();
  }
  EXPECT_EQ(r.status, PhaseStatus::kSolved);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace stance::contact

namespace stance::contact {
namespace {

TEST(TorquesFromImpulses, ReproducesPhaseOneTorquesAndBaseVelocity) {
  std::mt19937 rng(29);
  for (int trial = 0; trial < 40; ++trial) {
    const ContactProblem p = testing::RandomContactProblem(rng, 3 + trial % 6, 6 + 3 * (trial % 3));
    const Phase1Result r = SolvePhase1(p);
    ASSERT_EQ(r.status, PhaseStatus::kSolved) << "trial " << trial;
    VectorX x;
    Vector6 v_b_plus;
    TorquesFromImpulses(p, r.z, x, v_b_plus);
    const double scale = 1.0 + r.x.cwiseAbs().maxCoeff();
    EXPECT_LT((x - r.x).cwiseAbs().maxCoeff(), 1e-9 * scale) << "trial " << trial;
    EXPECT_LT((v_b_plus - r.v_b_plus).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + r.v_b_plus.norm()));
  }
  const ContactProblem p = testing::RandomContactProblem(rng, 4, 12);
  VectorX x;
  Vector6 v;
  EXPECT_THROW(TorquesFromImpulses(p, VectorX::Zero(7), x, v), std::invalid_argument);
}

}  // namespace
}  // namespace stance::contact
