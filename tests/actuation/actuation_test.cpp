// Actuation::Decide: which torques a tick sends, clamped and finite.
#include "stance/actuation/actuation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stance/core/allocation_counter.hpp"

namespace stance::actuation {
namespace {

using contact::PhaseStatus;

class ActuationTest : public ::testing::Test {
 protected:
  ActuationTest() : actuation_(Parameters()) {}
  static ActuationParameters Parameters() {
    ActuationParameters p;
    p.effort_limit = Vector3(10.0, 10.0, 2.0);
    p.posture = Vector3(0.5, -1.0, 0.0);
    p.safe_kp = 100.0;
    p.safe_kd = 4.0;
    return p;
  }
  Actuation actuation_;
  Command out_;
  double x1_[3] = {1.0, 2.0, 1.5};
  double x2_[3] = {1.1, 1.9, 1.4};
  double q_[3] = {0.4, -1.0, 0.01};
  double qd_[3] = {0.0, 0.5, 0.0};
};

TEST_F(ActuationTest, PhaseTwoSolvedIsNormal) {
  TickInputs in;
  in.phase1 = {true, PhaseStatus::kSolved, x1_};
  in.phase2 = {true, PhaseStatus::kSolved, x2_};
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kNormal);
  EXPECT_EQ(out_.reason, Reason::kNone);
  EXPECT_DOUBLE_EQ(out_.tau[0], 1.1);
  EXPECT_DOUBLE_EQ(out_.tau[1], 1.9);
  EXPECT_DOUBLE_EQ(out_.tau[2], 1.4);
  EXPECT_EQ(out_.saturated, 0);
}

TEST_F(ActuationTest, PhaseTwoLateFallsBackToPhaseOne) {
  TickInputs in;
  in.phase1 = {true, PhaseStatus::kSolved, x1_};
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kFallback);
  EXPECT_EQ(out_.reason, Reason::kPhase2Late);
  EXPECT_DOUBLE_EQ(out_.tau[1], 2.0);
}

TEST_F(ActuationTest, PhaseTwoFallbackStatusIsFallbackWithItsTorques) {
  TickInputs in;
  in.phase1 = {true, PhaseStatus::kSolved, x1_};
  in.phase2 = {true, PhaseStatus::kFallback, x1_};
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kFallback);
  EXPECT_EQ(out_.reason, Reason::kPhase2Failed);
}

TEST_F(ActuationTest, NonFinitePhaseTwoTorquesAreNeverSent) {
  double bad[3] = {1.0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  TickInputs in;
  in.phase1 = {true, PhaseStatus::kSolved, x1_};
  in.phase2 = {true, PhaseStatus::kSolved, bad};
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kFallback);
  EXPECT_EQ(out_.reason, Reason::kNonFinite);
  EXPECT_TRUE(out_.tau.allFinite());
  EXPECT_DOUBLE_EQ(out_.tau[1], 2.0);
}

TEST_F(ActuationTest, NothingArrivedIsSafeDampingTowardThePosture) {
  TickInputs in;
  in.q = q_;
  in.qd = qd_;
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kSafe);
  EXPECT_EQ(out_.reason, Reason::kInputsStale);
  // τ = kp (q_posture − q) − kd q̇
  EXPECT_NEAR(out_.tau[0], 100.0 * 0.1, 1e-12);
  EXPECT_NEAR(out_.tau[1], -4.0 * 0.5, 1e-12);
  EXPECT_NEAR(out_.tau[2], -1.0, 1e-12);
}

TEST_F(ActuationTest, SafeModeKeepsTheLastSolutionsTorquesAsFeedForward) {
  TickInputs in;
  in.q = q_;
  in.qd = qd_;
  double hold[3] = {-1.0, 2.0, 1.5};  // what held the robot before the outage
  in.hold_tau = hold;
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kSafe);
  // τ = τ_hold + kp (q_posture − q) − kd q̇
  EXPECT_NEAR(out_.tau[0], -1.0 + 100.0 * 0.1, 1e-12);
  EXPECT_NEAR(out_.tau[1], 2.0 - 4.0 * 0.5, 1e-12);
  EXPECT_NEAR(out_.tau[2], 1.5 - 1.0, 1e-12);
  EXPECT_EQ(out_.saturated, 0);
}

TEST_F(ActuationTest, SafeFeedForwardOffIsThePdAlone) {
  ActuationParameters p = Parameters();
  p.safe_feedforward = false;
  const Actuation pd_only(p);
  TickInputs in;
  in.q = q_;
  in.qd = qd_;
  in.hold_tau = x1_;
  pd_only.Decide(in, out_);
  EXPECT_NEAR(out_.tau[0], 100.0 * 0.1, 1e-12);
  EXPECT_NEAR(out_.tau[1], -4.0 * 0.5, 1e-12);
}

TEST_F(ActuationTest, ANonFiniteHeldTorqueIsLeftOutOfSafeMode) {
  double bad[3] = {1.0, std::numeric_limits<double>::infinity(), 1.0};
  TickInputs in;
  in.q = q_;
  in.qd = qd_;
  in.hold_tau = bad;
  actuation_.Decide(in, out_);
  EXPECT_TRUE(out_.tau.allFinite());
  EXPECT_NEAR(out_.tau[0], 100.0 * 0.1, 1e-12) << "the whole feed-forward is left out";
}

TEST_F(ActuationTest, SafeWithoutAStateSendsZeroEvenWithAHeldTorque) {
  TickInputs in;
  in.hold_tau = x1_;  // no state: nothing to damp from, nothing sent
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kSafe);
  EXPECT_EQ(out_.tau, Vector3::Zero());
}

TEST_F(ActuationTest, PhaseOneFailureIsSafe) {
  TickInputs in;
  in.phase1 = {true, PhaseStatus::kSolverFailure, x1_};
  in.phase2 = {true, PhaseStatus::kBadInput, x1_};
  in.q = q_;
  in.qd = qd_;
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kSafe);
  EXPECT_EQ(out_.reason, Reason::kPhase1Failed);
}

TEST_F(ActuationTest, SafeWithoutAStateSendsZero) {
  double nan_q[3] = {std::nan(""), 0.0, 0.0};
  TickInputs in;
  in.q = nan_q;
  in.qd = qd_;
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kSafe);
  EXPECT_EQ(out_.tau, Vector3::Zero());
}

TEST_F(ActuationTest, TorquesAreClampedToTheEffortLimits) {
  double big[3] = {50.0, -50.0, 3.0};
  TickInputs in;
  in.phase2 = {true, PhaseStatus::kSolved, big};
  actuation_.Decide(in, out_);
  EXPECT_EQ(out_.mode, Mode::kNormal);
  EXPECT_EQ(out_.saturated, 3);
  EXPECT_DOUBLE_EQ(out_.tau[0], 10.0);
  EXPECT_DOUBLE_EQ(out_.tau[1], -10.0);
  EXPECT_DOUBLE_EQ(out_.tau[2], 2.0);
}

TEST_F(ActuationTest, DecideAllocatesNothingOnceSized) {
  TickInputs in;
  in.phase2 = {true, PhaseStatus::kSolved, x2_};
  actuation_.Decide(in, out_);
  CountAllocations count;
  for (int k = 0; k < 100; ++k) actuation_.Decide(in, out_);
  EXPECT_EQ(count.count(), 0u);
}

TEST(ActuationParametersTest, RejectsNonPositiveLimitsAndSizeMismatch) {
  ActuationParameters p;
  p.effort_limit = Vector3(1.0, 0.0, 1.0);
  p.posture = Vector3::Zero();
  EXPECT_THROW(Actuation{p}, std::invalid_argument);
  p.effort_limit = VectorX::Ones(2);
  EXPECT_THROW(Actuation{p}, std::invalid_argument);
}

}  // namespace
}  // namespace stance::actuation
