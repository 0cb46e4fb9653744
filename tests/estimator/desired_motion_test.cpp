// DesiredMotion: posture hold, and a base sway whose joint reference keeps
// the feet where they stand, with consistent time derivatives.
#include "stance/estimator/desired_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stance/core/allocation_counter.hpp"

#include "robot_fixtures.hpp"

namespace stance::estimator {
namespace {

const std::string& kQuadruped = testing::kQuadrupedUrdf;

RobotState Standing(const model::Model& model) { return testing::StandingQuadruped(model); }

TEST(DesiredMotion, PostureHoldsStill) {
  VectorX q(3);
  q << 0.1, 0.2, 0.3;
  const DesiredMotion m = DesiredMotion::Posture(q);
  MotionSample s = m.MakeSample();
  m.Evaluate(1.7, s);
  EXPECT_TRUE(s.q.isApprox(q));
  EXPECT_TRUE(s.qd.isZero());
  EXPECT_TRUE(s.qdd.isZero());
  EXPECT_EQ(m.Offset(1.7), 0.0);
}

TEST(DesiredMotion, IkRecoversAKnownPosture) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const RobotState stand = Standing(model);
  RobotState guess = stand;
  guess.q.setConstant(0.3);
  guess.q[model.JointIndex("LF_KFE")] = -0.5;
  guess.q[model.JointIndex("RF_KFE")] = -0.5;
  guess.q[model.JointIndex("LH_KFE")] = -0.5;
  guess.q[model.JointIndex("RH_KFE")] = -0.5;
  const VectorX q = SolveFootIk(model, guess, model.FootCentres(stand));
  EXPECT_LT((q - stand.q).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(DesiredMotion, SwayKeepsFeetInPlaceAndDerivativesAgree) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const RobotState stand = Standing(model);
  SwayParameters p;
  p.amplitude = 0.03;
  p.frequency = 0.8;
  p.ramp = 0.5;
  const DesiredMotion m = DesiredMotion::Sway(model, stand, p);
  const std::vector<Vector3> feet0 = model.FootCentres(stand);
  MotionSample a = m.MakeSample(), b = m.MakeSample(), c = m.MakeSample();
  double worst_foot = 0.0, worst_qd = 0.0, worst_qdd = 0.0;
  const double dt = 1e-5;
  for (double t = 0.05; t < 2.0; t += 0.0937) {
    m.Evaluate(t, b);
    RobotState r = stand;
    r.p_WB += m.Offset(t) * m.direction();
    r.q = b.q;
    const std::vector<Vector3> feet = model.FootCentres(r);
    for (std::size_t k = 0; k < feet.size(); ++k)
      worst_foot = std::max(worst_foot, (feet[k] - feet0[k]).norm());
    m.Evaluate(t - dt, a);
    m.Evaluate(t + dt, c);
    worst_qd = std::max(worst_qd, ((c.q - a.q) / (2 * dt) - b.qd).cwiseAbs().maxCoeff());
    worst_qdd = std::max(worst_qdd, ((c.qd - a.qd) / (2 * dt) - b.qdd).cwiseAbs().maxCoeff());
  }
  std::printf("[ sway ] worst foot drift %.2e m, q̇ FD error %.2e rad/s, q̈ FD error %.2e rad/s²\n",
              worst_foot, worst_qd, worst_qdd);
  EXPECT_LT(worst_foot, 2e-6);  // cubic Hermite table error
  EXPECT_LT(worst_qd, 1e-4);
  EXPECT_LT(worst_qdd, 5e-2);                  // q'' is piecewise linear in d: small jumps at nodes
  EXPECT_NEAR(m.Offset(1.5625), 0.03, 1e-12);  // sin = 1, after the ramp
}

TEST(DesiredMotion, EvaluateDoesNotAllocate) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const DesiredMotion m = DesiredMotion::Sway(model, Standing(model), SwayParameters());
  MotionSample s = m.MakeSample();
  m.Evaluate(0.1, s);
  const CountAllocations allocations;
  for (int i = 0; i < 100; ++i) m.Evaluate(0.01 * i, s);
  EXPECT_EQ(allocations.count(), 0u);
}

TEST(DesiredMotion, BadSwayParametersThrow) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  SwayParameters p;
  p.direction = Vector3::UnitZ();
  EXPECT_THROW(DesiredMotion::Sway(model, Standing(model), p), std::invalid_argument);
  p = SwayParameters();
  p.samples = 4;
  EXPECT_THROW(DesiredMotion::Sway(model, Standing(model), p), std::invalid_argument);
}

}  // namespace
}  // namespace stance::estimator
