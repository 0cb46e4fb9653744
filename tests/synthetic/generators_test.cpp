// The generated contact problems are well formed and physically consistent:
// static equilibrium, planted feet, smooth sequences, seeded randomness.
#include "stance/synthetic/generators.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace stance::synthetic {
namespace {

/// Per-contact world forces (3n, [λ_N; λ_S; λ_T] per contact) that balance
/// the base rows R_b λ + f_b = 0 with minimum norm.
VectorX StaticContactForces(const contact::ContactProblem& p) {
  const Index n = p.contacts();
  MatrixX R_b(6, 3 * n);
  for (Index i = 0; i < n; ++i) {
    R_b.col(3 * i) = p.N.col(i).head<6>();
    R_b.col(3 * i + 1) = p.S.col(i).head<6>();
    R_b.col(3 * i + 2) = p.T.col(i).head<6>();
  }
  return R_b.completeOrthogonalDecomposition().solve(-p.f.head<6>());
}

TEST(GeneratorsTest, StandingProblemIsWellFormed) {
  const contact::ContactProblem p = StandingQuadruped();
  EXPECT_EQ(contact::Validate(p), "");
  EXPECT_EQ(p.nv(), 18);
  EXPECT_EQ(p.nq(), 12);
  EXPECT_EQ(p.contacts(), 4);
  EXPECT_EQ(p.v.norm(), 0.0);
  EXPECT_EQ(p.qdd_des.norm(), 0.0);
  EXPECT_TRUE(p.M.llt().info() == Eigen::Success);
}

TEST(GeneratorsTest, StaticStandingForcesSumToWeightAndAreSymmetric) {
  const Quadruped robot;
  const contact::ContactProblem p = StandingQuadruped();
  const VectorX lambda = StaticContactForces(p);
  const double mg = robot.TotalMass() * robot.params().gravity;
  double normal_sum = 0.0;
  for (Index i = 0; i < 4; ++i) {
    const double fn = lambda(3 * i);
    normal_sum += fn;
    EXPECT_GT(fn, 0.1 * mg) << "contact " << i << " pushes (COM inside the support)";
    EXPECT_LE(std::hypot(lambda(3 * i + 1), lambda(3 * i + 2)), p.mu(i) * fn) << "in the cone";
  }
  EXPECT_NEAR(normal_sum, mg, 1e-9 * mg);
  // The robot is mirror-symmetric left/right, so is the minimum-norm solution.
  EXPECT_NEAR(lambda(0), lambda(3), 1e-9 * mg) << "front left = front right";
  EXPECT_NEAR(lambda(6), lambda(9), 1e-9 * mg) << "hind left = hind right";
  // The base rows hold exactly: the weight is carried.
  MatrixX R_b(6, 12);
  for (Index i = 0; i < 4; ++i) {
    R_b.col(3 * i) = p.N.col(i).head<6>();
    R_b.col(3 * i + 1) = p.S.col(i).head<6>();
    R_b.col(3 * i + 2) = p.T.col(i).head<6>();
  }
  EXPECT_LT((R_b * lambda + p.f.head<6>()).norm(), 1e-9 * mg);
  // In impulse units over one step: Σ c_N = m g h.
  EXPECT_NEAR(normal_sum * p.h, mg * p.h, 1e-12);
}

TEST(GeneratorsTest, SoleLayoutsGiveTheRequestedContactCounts) {
  for (int k : {1, 2, 4, 8, 10, 16}) {
    ContactLayout layout;
    layout.points_per_foot = k;
    const contact::ContactProblem p = StandingQuadruped(layout);
    EXPECT_EQ(contact::Validate(p), "");
    EXPECT_EQ(p.contacts(), 4 * k);
    // Static equilibrium still carries the weight.
    const VectorX lambda = StaticContactForces(p);
    double normal_sum = 0.0;
    for (Index i = 0; i < p.contacts(); ++i) normal_sum += lambda(3 * i);
    EXPECT_NEAR(normal_sum, -p.f(5), 1e-9 * std::abs(p.f(5))) << k << " points per foot";
  }
}

TEST(GeneratorsTest, SequenceKeepsFeetPlanted) {
  SwayParameters sway;
  sway.ticks = 2000;
  const StandingSequence seq(sway);
  for (Index k : {Index{0}, Index{137}, Index{999}, Index{1999}}) {
    const double t = static_cast<double>(k) * sway.h;
    const QuadrupedState s = seq.StateAt(t);
    for (int leg = 0; leg < kLegs; ++leg) {
      EXPECT_LT((seq.robot().FootPosition(s, leg) - seq.foot(leg)).norm(), 1e-12);
    }
    const contact::ContactProblem p = seq.Problem(k);
    EXPECT_EQ(contact::Validate(p), "");
    // Contact point velocities are zero: Nᵀv = Sᵀv = Tᵀv = 0.
    EXPECT_LT((p.N.transpose() * p.v).norm(), 1e-9);
    EXPECT_LT((p.S.transpose() * p.v).norm(), 1e-9);
    EXPECT_LT((p.T.transpose() * p.v).norm(), 1e-9);
    EXPECT_GT(p.v.head<6>().norm(), 0.0) << "the base moves";
  }
}

TEST(GeneratorsTest, SequenceChangesSmoothlyFromTickToTick) {
  const StandingSequence seq;
  double max_step = 0.0, max_value = 0.0;
  contact::ContactProblem a = seq.Problem(500), b;
  for (Index k = 501; k < 520; ++k) {
    seq.Fill(k, b);
    max_step = std::max({max_step, (b.M - a.M).norm(), (b.f - a.f).norm(), (b.N - a.N).norm(),
                         (b.qdd_des - a.qdd_des).norm()});
    max_value = std::max({max_value, b.M.norm(), b.f.norm(), b.N.norm()});
    a = b;
  }
  EXPECT_GT(max_step, 0.0);
  EXPECT_LT(max_step, 1e-3 * max_value) << "one tick (1 ms) moves every term by < 0.1 %";
}

TEST(GeneratorsTest, DesiredAccelerationVanishesForAStillRobot) {
  SwayParameters still;
  still.amplitude.setZero();
  still.angle_amplitude.setZero();
  const StandingSequence seq(still);
  const contact::ContactProblem p = seq.Problem(42);
  EXPECT_LT(p.qdd_des.norm(), 1e-9);
  EXPECT_LT(p.v.norm(), 1e-9);
}

TEST(GeneratorsTest, RandomProblemsAreSeededAndWellFormed) {
  RandomProblemParameters params;
  params.contacts = 6;
  const contact::ContactProblem a = RandomFeasibleProblem(params, 1234);
  const contact::ContactProblem b = RandomFeasibleProblem(params, 1234);
  const contact::ContactProblem c = RandomFeasibleProblem(params, 1235);
  EXPECT_EQ(contact::Validate(a), "");
  EXPECT_EQ((a.M - b.M).norm() + (a.N - b.N).norm() + (a.f - b.f).norm(), 0.0);
  EXPECT_GT((a.M - c.M).norm(), 0.0);
  EXPECT_TRUE(a.M.llt().info() == Eigen::Success);
  // The feasibility argument rests on positive linear-z entries of N_b.
  for (Index i = 0; i < a.contacts(); ++i) EXPECT_GE(a.N(5, i), 0.8);
  params.effort_limits = true;
  params.nq = 3;
  const contact::ContactProblem d = RandomFeasibleProblem(params, 7);
  EXPECT_EQ(contact::Validate(d), "");
  EXPECT_EQ(d.nv(), 9);
}

}  // namespace
}  // namespace stance::synthetic
