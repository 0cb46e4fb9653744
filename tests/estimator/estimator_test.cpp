// Estimate(): M and f against Simbody's forward dynamics, contact Jacobians
// against finite differences, static torques of a standing robot against a
// hand calculation, our own tree operators against Simbody's, the contact
// set's hysteresis, allocations.
#include "stance/estimator/estimator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <random>

#include "stance/core/allocation_counter.hpp"
#include "stance/contact/contact_problem.hpp"
#include "stance/model/simbody.hpp"
#include "stance/model/simbody_builder.hpp"

#include "robot_fixtures.hpp"

namespace stance::estimator {
namespace {

const std::string& kQuadruped = testing::kQuadrupedUrdf;
const std::string& kLarge = testing::kLargeQuadrupedUrdf;
constexpr double kG = 9.81;

RobotState RandomState(const model::Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState s = model.MakeRobotState();
  s.p_WB = Vector3(u(rng), u(rng), 0.5 + u(rng));
  s.q_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  for (Index k = 0; k < model.nq(); ++k) s.q[k] = u(rng);
  for (Index k = 0; k < model.nv(); ++k) s.v[k] = 2.0 * u(rng);
  return s;
}

RobotState Standing(const model::Model& model, double theta) {
  return testing::StandingQuadruped(model, theta);
}

EstimatorParameters AllFeetActive() {
  EstimatorParameters p;
  p.detection.activate_gap = 1e3;
  p.detection.release_gap = 1e3;
  p.detection.max_approach_speed = 1e3;
  p.detection.max_activate_speed = 1e3;
  p.detection.release_speed = 1e3;
  return p;
}

TEST(Estimator, MassMatrixAndBiasAgreeWithSimbodyForwardDynamics) {
  const model::Model model = model::Model::FromUrdfFile(kLarge);
  // A second Simbody system with the same bodies, gravity, and random applied
  // generalized forces τ (base included): M u̇ − f must give back τ.
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::Force::Gravity gravity(forces, matter, model::ToSimTK(model.description().gravity));
  SimTK::Force::DiscreteForces applied(forces, matter);
  model::AddBodies(model.description(), matter);
  system.realizeTopology();
  SimTK::State s = system.getDefaultState();

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Workspace ws(model);
  contact::ContactProblem problem;
  const DesiredMotion motion = DesiredMotion::Posture(VectorX::Zero(model.nq()));
  const MotionSample desired = motion.MakeSample();
  for (int trial = 0; trial < 10; ++trial) {
    const RobotState robot = RandomState(model, rng);
    VectorX tau(model.nv());
    for (Index i = 0; i < tau.size(); ++i) tau[i] = u(rng);
    SimTK::Vector tau_s(static_cast<int>(tau.size()));
    for (int i = 0; i < tau_s.size(); ++i) tau_s[i] = tau[i];
    model::ToSimbody(robot, s);
    applied.setAllMobilityForces(s, tau_s);
    system.realize(s, SimTK::Stage::Acceleration);
    VectorX udot(model.nv());
    for (int i = 0; i < udot.size(); ++i) udot[i] = s.getUDot()[i];

    ASSERT_EQ(Estimate(model, EstimatorParameters(), robot, desired, ws, problem),
              EstimateStatus::kOk);
    const VectorX residual = problem.M * udot - problem.f - tau;
    EXPECT_LT(residual.norm(), 1e-9 * (1.0 + tau.norm())) << residual.transpose();
    EXPECT_LT((problem.M - problem.M.transpose()).norm(), 1e-12 * problem.M.norm());
    EXPECT_EQ(Eigen::LLT<MatrixX>(problem.M).info(), Eigen::Success);
  }
}

TEST(Estimator, ContactJacobiansMatchFiniteDifferencesOfFootPoints) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  std::mt19937 rng(11);
  const EstimatorParameters params = AllFeetActive();
  const MotionSample desired = DesiredMotion::Posture(VectorX::Zero(model.nq())).MakeSample();
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const RobotState robot = RandomState(model, rng);
    Workspace ws(model);
    contact::ContactProblem problem;
    ASSERT_EQ(Estimate(model, params, robot, desired, ws, problem), EstimateStatus::kOk);
    ASSERT_EQ(problem.contacts(), model.num_feet());
    // Body-fixed contact points P (at ε = 0), then their positions along
    // q(ε) = q ⊕ ε v (base: p += ε v_lin, R = exp(ε ω) R; joints: q += ε q̇).
    SimTK::State s = model.default_state();
    auto place = [&](double eps) {
      RobotState r = robot;
      r.p_WB += eps * robot.v.segment<3>(3);
      const Vector3 w = robot.v.head<3>();
      r.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(eps * w.norm(), w.normalized())) * robot.q_WB;
      r.q += eps * robot.v.tail(model.nq());
      model::ToSimbody(r, s);
      model.system().realize(s, SimTK::Stage::Position);
    };
    place(0.0);
    std::vector<SimTK::Vec3> p_BP;
    for (Index i = 0; i < problem.contacts(); ++i) {
      const auto& foot = model.description().feet[static_cast<std::size_t>(i)];
      p_BP.push_back(model.mobilized_body(foot.body).findStationAtGroundPoint(
          s, model::ToSimTK(ws.feet()[static_cast<std::size_t>(i)].p_WP)));
    }
    const double eps = 1e-6;
    for (Index i = 0; i < problem.contacts(); ++i) {
      const auto& foot = model.description().feet[static_cast<std::size_t>(i)];
      const SimTK::MobilizedBody& body = model.mobilized_body(foot.body);
      place(+eps);
      const Vector3 pp =
          model::ToEigen(body.findStationLocationInGround(s, p_BP[static_cast<std::size_t>(i)]));
      place(-eps);
      const Vector3 pm =
          model::ToEigen(body.findStationLocationInGround(s, p_BP[static_cast<std::size_t>(i)]));
      const Vector3 v_fd = (pp - pm) / (2 * eps);
      const Matrix3& R = ws.feet()[static_cast<std::size_t>(i)].R_WK;
      const Vector3 v_J = R * Vector3(problem.S.col(i).dot(robot.v), problem.T.col(i).dot(robot.v),
                                      problem.N.col(i).dot(robot.v));
      const double err = (v_fd - v_J).norm() / (1.0 + v_fd.norm());
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-6) << "foot " << i << " fd " << v_fd.transpose() << " J "
                           << v_J.transpose();
    }
  }
  std::printf("[ jacobian ] worst relative FD error %.2e (central differences, eps 1e-6)\n", worst);
}

TEST(Estimator, StaticTorquesOfStandingRobotMatchHandCalculation) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const double theta = 0.75, s = std::sin(theta);
  const RobotState robot = Standing(model, theta);
  Workspace ws(model);
  contact::ContactProblem problem;
  const MotionSample desired = DesiredMotion::Posture(robot.q).MakeSample();
  ASSERT_EQ(Estimate(model, EstimatorParameters(), robot, desired, ws, problem),
            EstimateStatus::kOk);
  ASSERT_EQ(problem.contacts(), 4);
  EXPECT_EQ(contact::Validate(problem), "");

  // Hand: masses hip 0.6, thigh 1.0 (COM 0.06 down the thigh), shank 0.25
  // (0.10 down the shank), foot 0.05 (at the shank's end). Feet lie under the
  // hips (x = ±0.22); the bent legs move the COM back to
  const double m = 15.6, mt = 1.0, ms = 0.25, mf = 0.05;
  const double x_com = 4 * (mt * (-0.06 * s) + ms * (-0.12 * s)) / m;
  // vertical forces only, left = right: moments about the y axis balance when
  const double f_front = m * kG / 2 * (x_com + 0.22) / 0.44;
  const double f_hind = m * kG / 2 - f_front;
  // Joint torques that hold each leg (equilibrium of the subtree below each joint):
  auto knee = [&](double F) { return 0.22 * s * F - (0.10 * ms + 0.22 * mf) * kG * s; };
  const double hfe = kG * s * (0.06 * mt + 0.12 * ms);
  auto haa = [&](double F, double side) {
    return side * (-0.08 * F + kG * (0.6 * 0.04 + 1.3 * 0.08));
  };

  VectorX F(4);
  VectorX expected(12);
  for (Index i = 0; i < 4; ++i) {
    const std::string link =
        model.description()
            .feet[static_cast<std::size_t>(ws.active()[static_cast<std::size_t>(i)])]
            .link;
    F[i] = link[1] == 'F' ? f_front : f_hind;
    const std::string leg = link.substr(0, 2);
    const double side = leg[0] == 'L' ? 1.0 : -1.0;
    expected[model.JointIndex(leg + "_HAA")] = haa(F[i], side);
    expected[model.JointIndex(leg + "_HFE")] = hfe;
    expected[model.JointIndex(leg + "_KFE")] = knee(F[i]);
  }
  // Statics: 0 = f + N F + [0; τ].
  const VectorX generalized = problem.f + problem.N * F;
  EXPECT_LT(generalized.head<6>().norm(), 1e-9)
      << "hand forces not in equilibrium: " << generalized.head<6>().transpose();
  const VectorX tau = -generalized.tail(12);
  std::printf("[ statics ] front foot %.3f N, hind %.3f N; LF knee %.4f N·m (hand %.4f)\n", f_front,
              f_hind, tau[model.JointIndex("LF_KFE")], knee(f_front));
  EXPECT_LT((tau - expected).cwiseAbs().maxCoeff(), 1e-9) << (tau - expected).transpose();
}

TEST(Estimator, ContactSetHasHysteresis) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const EstimatorParameters params;  // activate ≤ 2 mm, release > 6 mm
  const RobotState touching = Standing(model, 0.75);
  const MotionSample desired = DesiredMotion::Posture(touching.q).MakeSample();
  contact::ContactProblem problem;
  auto lifted = [&](double dz, double vz) {
    RobotState r = touching;
    r.p_WB.z() += dz;
    r.v[5] = vz;
    return r;
  };
  Workspace ws(model);
  ASSERT_EQ(Estimate(model, params, lifted(0.0, 0.0), desired, ws, problem), EstimateStatus::kOk);
  EXPECT_EQ(problem.contacts(), 4);
  EXPECT_NEAR(ws.feet()[0].gap, 0.0, 1e-12);
  Estimate(model, params, lifted(0.004, 0.0), desired, ws, problem);
  EXPECT_EQ(problem.contacts(), 4) << "inside the band an active foot stays active";
  Estimate(model, params, lifted(0.008, 0.0), desired, ws, problem);
  EXPECT_EQ(problem.contacts(), 0) << "above release_gap it is released";
  Estimate(model, params, lifted(0.004, 0.0), desired, ws, problem);
  EXPECT_EQ(problem.contacts(), 0) << "inside the band an inactive foot stays inactive";
  Estimate(model, params, lifted(0.001, -0.5), desired, ws, problem);
  EXPECT_EQ(problem.contacts(), 0) << "a foot still hitting the ground fast is not activated";
  Estimate(model, params, lifted(0.001, -0.01), desired, ws, problem);
  EXPECT_EQ(problem.contacts(), 4);
  EXPECT_TRUE(ws.contact_set_changed());
  Estimate(model, params, lifted(0.001, 0.5), desired, ws, problem);
  EXPECT_EQ(problem.contacts(), 0) << "fast separation releases";
}

TEST(Estimator, DesiredAccelerationIsReferencePlusPd) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState robot = RandomState(model, rng);
  MotionSample desired = DesiredMotion::Posture(VectorX::Zero(12)).MakeSample();
  for (Index k = 0; k < 12; ++k) {
    desired.q[k] = u(rng);
    desired.qd[k] = u(rng);
    desired.qdd[k] = u(rng);
  }
  EstimatorParameters params;
  params.gains.kp = 100.0;
  params.gains.kd = 20.0;
  Workspace ws(model);
  contact::ContactProblem problem;
  ASSERT_EQ(Estimate(model, params, robot, desired, ws, problem), EstimateStatus::kOk);
  const VectorX expected =
      desired.qdd + 100.0 * (desired.q - robot.q) + 20.0 * (desired.qd - robot.v.tail(12));
  EXPECT_TRUE(problem.qdd_des.isApprox(expected));
  EXPECT_TRUE(problem.v.isApprox(robot.v));
  EXPECT_DOUBLE_EQ(problem.h, params.h);
  EXPECT_TRUE(problem.effort_limit.isApprox(model.effort_limits()));
}

TEST(Estimator, BaseTaskMakesDesiredAccelerationsConsistentWithTheStance) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const RobotState nominal = Standing(model, 0.75);
  // Perturbed: base 1 mm high and drifting, joints off, feet still touching.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState robot = nominal;
  robot.p_WB.z() -= 0.0005;
  for (Index i = 0; i < model.nv(); ++i) robot.v[i] = 0.01 * u(rng);
  for (Index k = 0; k < model.nq(); ++k) robot.q[k] += 0.002 * u(rng);
  const DesiredMotion motion = DesiredMotion::Posture(nominal);
  const MotionSample desired = motion.MakeSample();
  EstimatorParameters params;
  Workspace ws(model);
  contact::ContactProblem problem;
  ASSERT_EQ(Estimate(model, params, robot, desired, ws, problem), EstimateStatus::kOk);
  ASSERT_TRUE(ws.base_task_active());
  ASSERT_EQ(problem.contacts(), 4);
  // The base acceleration the task asked for (small errors: no saturation).
  const PdGains& g = params.base_task.gains;
  Vector6 a_b;
  const Eigen::AngleAxisd rot(nominal.q_WB * robot.q_WB.conjugate());
  a_b.head<3>() = g.kp * rot.angle() * rot.axis() - g.kd * robot.v.head<3>();
  a_b.tail<3>() = g.kp * (nominal.p_WB - robot.p_WB) - g.kd * robot.v.segment<3>(3);
  ASSERT_LT(a_b.tail<3>().norm(), params.base_task.max_acceleration);
  // After the step the active feet do not move: J (v + h [a_b; q̈_des]) = 0.
  VectorX v_plus = robot.v;
  v_plus.head<6>() += params.h * a_b;
  v_plus.tail(12) += params.h * problem.qdd_des;
  double worst = 0.0;
  for (Index i = 0; i < 4; ++i) {
    worst =
        std::max({worst, std::abs(problem.N.col(i).dot(v_plus)),
                  std::abs(problem.S.col(i).dot(v_plus)), std::abs(problem.T.col(i).dot(v_plus))});
  }
  EXPECT_LT(worst, 1e-9) << "foot velocity after the step";
  // Without the base task the joint PD alone is not consistent.
  params.base_task.enabled = false;
  Workspace ws2(model);
  contact::ContactProblem plain;
  Estimate(model, params, robot, desired, ws2, plain);
  EXPECT_FALSE(ws2.base_task_active());
  EXPECT_GT((plain.qdd_des - problem.qdd_des).norm(), 1e-3);
}

TEST(Estimator, BadStateIsAStatusNotAnException) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  RobotState robot = Standing(model, 0.75);
  robot.v[3] = std::nan("");
  Workspace ws(model);
  contact::ContactProblem problem;
  const MotionSample desired = DesiredMotion::Posture(robot.q).MakeSample();
  EXPECT_EQ(Estimate(model, EstimatorParameters(), robot, desired, ws, problem),
            EstimateStatus::kBadState);
  robot.v.resize(3);
  EXPECT_EQ(Estimate(model, EstimatorParameters(), robot, desired, ws, problem),
            EstimateStatus::kBadState);
  EXPECT_STREQ(ToString(EstimateStatus::kBadState), "bad_state");
}

TEST(Estimator, ContactForcesUseTheContactFrames) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const RobotState robot = Standing(model, 0.75);
  Workspace ws(model);
  contact::ContactProblem problem;
  Estimate(model, EstimatorParameters(), robot, DesiredMotion::Posture(robot.q).MakeSample(), ws,
           problem);
  ASSERT_EQ(problem.contacts(), 4);
  VectorX z = VectorX::Zero(20);
  z[1] = 0.04;        // c_N of contact 1
  z[4 + 1] = 0.003;   // c_S⁺
  z[8 + 1] = 0.001;   // c_S⁻
  z[16 + 1] = 0.002;  // c_T⁻
  std::vector<Vector3> forces;
  ContactForces(ws, z, 0.001, forces);
  const std::size_t foot = static_cast<std::size_t>(ws.active()[1]);
  EXPECT_TRUE(forces[foot].isApprox(Vector3(2.0, -2.0, 40.0), 1e-12)) << forces[foot].transpose();
  EXPECT_TRUE(forces[static_cast<std::size_t>(ws.active()[0])].isZero());
}

TEST(Estimator, OwnTreeOperatorsEqualSimbodysCalcMResidualAndStationJacobian) {
  // Estimate() computes M, f and the contact Jacobians itself from Simbody's
  // cached kinematics (Simbody's operators allocate); they must equal
  // calcM, −calcResidualForceIgnoringConstraints (gravity applied) and
  // calcStationJacobian at random moving states, on both robots.
  for (const std::string* path : {&kQuadruped, &kLarge}) {
    const model::Model model = model::Model::FromUrdfFile(*path);
    std::mt19937 rng(17);
    const SimTK::SimbodyMatterSubsystem& matter = model.matter();
    const int nv = static_cast<int>(model.nv());
    for (int trial = 0; trial < 20; ++trial) {
      const RobotState robot = RandomState(model, rng);
      Workspace ws(model);
      contact::ContactProblem problem;
      const MotionSample desired = DesiredMotion::Posture(robot).MakeSample();
      ASSERT_EQ(Estimate(model, AllFeetActive(), robot, desired, ws, problem), EstimateStatus::kOk);

      SimTK::State s = model.default_state();
      model::ToSimbody(robot, s);
      model.system().realize(s, SimTK::Stage::Velocity);
      SimTK::Matrix M;
      matter.calcM(s, M);
      SimTK::Vector_<SimTK::SpatialVec> gravity(matter.getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
      const SimTK::Vec3 g = model::ToSimTK(model.description().gravity);
      for (Index b = 0; b < model.num_bodies(); ++b) {
        const SimTK::MobilizedBody& mobod = model.mobilized_body(b);
        const double mass = model.description().bodies[static_cast<std::size_t>(b)].mass;
        const SimTK::Vec3 r = mobod.findStationLocationInGround(s, mobod.getBodyMassCenterStation(s)) -
                              mobod.getBodyOriginLocation(s);
        gravity[mobod.getMobilizedBodyIndex()] = SimTK::SpatialVec(r % (mass * g), mass * g);
      }
      SimTK::Vector residual;
      matter.calcResidualForceIgnoringConstraints(s, SimTK::Vector(), gravity, SimTK::Vector(), residual);
      double m_err = 0.0, f_err = 0.0, m_scale = 0.0, f_scale = 0.0;
      for (int i = 0; i < nv; ++i) {
        f_err = std::max(f_err, std::abs(problem.f[i] + residual[i]));
        f_scale = std::max(f_scale, std::abs(residual[i]));
        for (int j = 0; j < nv; ++j) {
          m_err = std::max(m_err, std::abs(problem.M(i, j) - M(i, j)));
          m_scale = std::max(m_scale, std::abs(M(i, j)));
        }
      }
      EXPECT_LT(m_err, 1e-12 * m_scale) << *path << " trial " << trial;
      EXPECT_LT(f_err, 1e-11 * (1.0 + f_scale)) << *path << " trial " << trial;
      ASSERT_EQ(problem.contacts(), model.num_feet());
      for (Index i = 0; i < problem.contacts(); ++i) {
        const std::size_t k = static_cast<std::size_t>(ws.active()[static_cast<std::size_t>(i)]);
        const model::FootDescription& foot = model.description().feet[k];
        const SimTK::MobilizedBody& mobod = model.mobilized_body(foot.body);
        const SimTK::Vec3 p_BP = mobod.findStationAtGroundPoint(s, model::ToSimTK(ws.feet()[k].p_WP));
        SimTK::Matrix J;
        matter.calcStationJacobian(s, mobod.getMobilizedBodyIndex(), p_BP, J);
        const Matrix3& R = ws.feet()[k].R_WK;
        for (int c = 0; c < nv; ++c) {
          const Vector3 Jc(J(0, c), J(1, c), J(2, c));
          EXPECT_NEAR(problem.S(c, i), Jc.dot(R.col(0)), 1e-12) << *path << " column " << c;
          EXPECT_NEAR(problem.T(c, i), Jc.dot(R.col(1)), 1e-12) << *path << " column " << c;
          EXPECT_NEAR(problem.N(c, i), Jc.dot(R.col(2)), 1e-12) << *path << " column " << c;
        }
      }
    }
  }
}

TEST(Estimator, TickDoesNotAllocate) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  const RobotState robot = Standing(model, 0.75);
  Workspace ws(model);
  contact::ContactProblem problem;
  const MotionSample desired = DesiredMotion::Posture(robot).MakeSample();  // base task on
  Estimate(model, EstimatorParameters(), robot, desired, ws, problem);      // sizes everything
  ASSERT_TRUE(ws.base_task_active());
  RobotState moved = robot;
  moved.v[0] = 0.01;
  std::size_t count = 0;
  {
    const CountAllocations allocations;
    Estimate(model, EstimatorParameters(), moved, desired, ws, problem);
    count = allocations.count();
  }
  // M, f and the Jacobians are our own (Simbody's calcM, residual and
  // station-Jacobian operators made 145 allocations here); realize() and
  // the cached kinematics allocate nothing.
  EXPECT_EQ(count, 0u);
}

}  // namespace
}  // namespace stance::estimator
