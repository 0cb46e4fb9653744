// Physics checks of the synthetic quadruped: inertia, Jacobians, gravity and
// velocity-product forces against finite differences and conservation laws.
#include "stance/synthetic/quadruped.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

namespace stance::synthetic {
namespace {

constexpr double kStep = 1e-6;  // finite-difference step [s]

/// A generic state: random joint angles (legs bent), a tilted base and a
/// random velocity, seeded.
QuadrupedState RandomState(std::uint64_t seed, double velocity_scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  QuadrupedState s;
  s.p_WB = Vector3(0.1 * u(rng), 0.1 * u(rng), 0.3 + 0.05 * u(rng));
  s.R_WB = Eigen::AngleAxisd(0.5 * u(rng), Vector3(u(rng), u(rng), u(rng)).normalized())
               .toRotationMatrix();
  for (int leg = 0; leg < kLegs; ++leg) {
    s.q(3 * leg + 0) = 0.3 * u(rng);
    s.q(3 * leg + 1) = -0.6 + 0.4 * u(rng);
    s.q(3 * leg + 2) = 1.2 + 0.4 * u(rng);
  }
  for (Index i = 0; i < s.v.size(); ++i) s.v(i) = velocity_scale * u(rng);
  return s;
}

VectorX Unit(Index i) { return VectorX::Unit(kQuadrupedNv, i); }

TEST(QuadrupedTest, MassMatrixIsSymmetricPositiveDefinite) {
  const Quadruped robot;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const MatrixX M = robot.MassMatrix(RandomState(seed));
    ASSERT_EQ(M.rows(), 18);
    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::SelfAdjointEigenSolver<MatrixX> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-6 * eig.eigenvalues().maxCoeff()) << "seed " << seed;
  }
}

TEST(QuadrupedTest, BaseBlockIsTheCompositeRigidBodyInertia) {
  // The linear-linear block of M is m_total·I and the linear momentum rows
  // give m_total times the COM velocity (checked by finite differences).
  const Quadruped robot;
  const QuadrupedState s = RandomState(3);
  const MatrixX M = robot.MassMatrix(s);
  EXPECT_LT((M.block<3, 3>(3, 3) - robot.TotalMass() * Matrix3::Identity()).norm(), 1e-12);
  const Vector3 com_rate = (robot.CenterOfMass(Quadruped::Advance(s, s.v, kStep)) -
                            robot.CenterOfMass(Quadruped::Advance(s, s.v, -kStep))) /
                           (2 * kStep);
  const Vector3 momentum = (M * s.v).segment<3>(3);
  EXPECT_LT((momentum - robot.TotalMass() * com_rate).norm(), 1e-7 * momentum.norm());
}

TEST(QuadrupedTest, FootJacobianMatchesFiniteDifferences) {
  const Quadruped robot;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const QuadrupedState s = RandomState(seed);
    for (int leg = 0; leg < kLegs; ++leg) {
      const MatrixX J = robot.ShankPointJacobian(s, leg, robot.FootPosition(s, leg));
      for (Index k = 0; k < kQuadrupedNv; ++k) {
        const Vector3 fd = (robot.FootPosition(Quadruped::Advance(s, Unit(k), kStep), leg) -
                            robot.FootPosition(Quadruped::Advance(s, Unit(k), -kStep), leg)) /
                           (2 * kStep);
        EXPECT_LT((J.col(k) - fd).norm(), 1e-8) << "leg " << leg << " column " << k;
      }
    }
  }
}

TEST(QuadrupedTest, BiasAccelerationIsTheTimeDerivativeOfTheJacobian) {
  const Quadruped robot;
  const QuadrupedState s = RandomState(7);
  for (int leg = 0; leg < kLegs; ++leg) {
    auto foot_velocity = [&](double dt) {
      const QuadrupedState moved = Quadruped::Advance(s, s.v, dt);
      return Vector3(robot.ShankPointJacobian(moved, leg, robot.FootPosition(moved, leg)) * s.v);
    };
    const Vector3 fd = (foot_velocity(kStep) - foot_velocity(-kStep)) / (2 * kStep);
    const Vector3 bias = robot.ShankPointBiasAcceleration(s, leg, robot.FootPosition(s, leg));
    EXPECT_LT((bias - fd).norm(), 1e-6 * (1.0 + bias.norm())) << "leg " << leg;
  }
}

TEST(QuadrupedTest, GravityForceHasTotalWeightAndComMoment) {
  const Quadruped robot;
  const QuadrupedState s = RandomState(11);
  const VectorX g = robot.GravityForce(s);
  const double mg = robot.TotalMass() * robot.params().gravity;
  EXPECT_NEAR(robot.TotalMass(), 13.6, 1e-12);
  EXPECT_LT((g.segment<3>(3) - Vector3(0, 0, -mg)).norm(), 1e-12);
  const Vector3 moment = (robot.CenterOfMass(s) - s.p_WB).cross(Vector3(0, 0, -mg));
  EXPECT_LT((g.head<3>() - moment).norm(), 1e-12);
}

TEST(QuadrupedTest, GravityForceIsMinusTheGradientOfPotentialEnergy) {
  const Quadruped robot;
  const QuadrupedState s = RandomState(13);
  const VectorX g = robot.GravityForce(s);
  const double mg = robot.TotalMass() * robot.params().gravity;
  for (Index k = 0; k < kQuadrupedNv; ++k) {
    const double up = robot.CenterOfMass(Quadruped::Advance(s, Unit(k), kStep)).z();
    const double down = robot.CenterOfMass(Quadruped::Advance(s, Unit(k), -kStep)).z();
    EXPECT_NEAR(g(k), -mg * (up - down) / (2 * kStep), 1e-7) << "direction " << k;
  }
}

TEST(QuadrupedTest, VelocityProductForceSatisfiesThePowerIdentity) {
  // dT/dt = vᵀ M v̇ + ½ vᵀ Ṁ v and the inertia forces' power is vᵀ(M v̇ + b),
  // so vᵀ b = ½ vᵀ Ṁ v, with Ṁ by finite differences along the motion.
  const Quadruped robot;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const QuadrupedState s = RandomState(seed);
    const MatrixX Mdot = (robot.MassMatrix(Quadruped::Advance(s, s.v, kStep)) -
                          robot.MassMatrix(Quadruped::Advance(s, s.v, -kStep))) /
                         (2 * kStep);
    const double lhs = s.v.dot(robot.VelocityProductForce(s));
    const double rhs = 0.5 * s.v.dot(Mdot * s.v);
    EXPECT_NEAR(lhs, rhs, 1e-6 * (1.0 + std::abs(rhs))) << "seed " << seed;
  }
}

TEST(QuadrupedTest, VelocityProductForceIsQuadraticInVelocity) {
  const Quadruped robot;
  QuadrupedState s = RandomState(5);
  const VectorX b1 = robot.VelocityProductForce(s);
  s.v *= 2.0;
  const VectorX b2 = robot.VelocityProductForce(s);
  EXPECT_LT((b2 - 4.0 * b1).norm(), 1e-10 * b2.norm());
  s.v.setZero();
  EXPECT_EQ(robot.VelocityProductForce(s).norm(), 0.0);
}

TEST(QuadrupedTest, InverseKinematicsRoundTrips) {
  const Quadruped robot;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const QuadrupedState s = RandomState(seed);
    for (int leg = 0; leg < kLegs; ++leg) {
      Vector3 q_leg;
      ASSERT_TRUE(
          robot.LegInverseKinematics(s.p_WB, s.R_WB, leg, robot.FootPosition(s, leg), q_leg));
      EXPECT_LT((q_leg - s.q.segment<3>(3 * leg)).norm(), 1e-9) << "leg " << leg;
    }
  }
  Vector3 q_leg;
  EXPECT_FALSE(robot.LegInverseKinematics(Vector3(0, 0, 0.3), Matrix3::Identity(), 0,
                                          Vector3(0.2, 0.16, -1.0), q_leg));
}

}  // namespace
}  // namespace stance::synthetic
