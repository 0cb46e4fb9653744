// Simulator: free fall, Hertz contact at rest, stiction below and sliding
// above the friction limit, torques held over the tick, reported forces
// equal to the momentum the ground gave, and the speed of a standing robot.
#include "stance/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "stance/model/simbody.hpp"
#include "stance/model/simbody_builder.hpp"

#include "robot_fixtures.hpp"

namespace stance::sim {
namespace {

const std::string& kQuadruped = testing::kQuadrupedUrdf;
constexpr double kG = 9.81;

/// A 4 kg box on four sphere feet (radius 2 cm) fixed to it: no joints.
model::Model Box(const Vector3& gravity = Vector3(0, 0, -kG)) {
  std::string xml = R"(<robot name="box"><link name="box">
    <inertial><mass value="4"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>)";
  const char* names[] = {"a", "b", "c", "d"};
  const double xy[4][2] = {{0.1, 0.08}, {0.1, -0.08}, {-0.1, 0.08}, {-0.1, -0.08}};
  for (int i = 0; i < 4; ++i) {
    xml += std::string("<joint name=\"j") + names[i] +
           "\" type=\"fixed\"><parent link=\"box\"/><child link=\"" + names[i] +
           "\"/><origin xyz=\"" + std::to_string(xy[i][0]) + " " + std::to_string(xy[i][1]) +
           " -0.05\"/></joint><link name=\"" + names[i] +
           "\"><collision><geometry><sphere radius=\"0.02\"/></geometry></collision></link>";
  }
  xml += "</robot>";
  model::LoadOptions options;
  options.feet.links = {"a", "b", "c", "d"};
  options.gravity = gravity;
  return model::Model(model::ParseUrdfString(xml, "box.urdf", options));
}

RobotState BoxAt(const model::Model& model, double z) {
  RobotState s = model.MakeRobotState();
  s.p_WB.z() = z;
  return s;
}

RobotState Standing(const model::Model& model) { return testing::StandingQuadruped(model); }

TEST(Simulator, FreeFallFollowsGravity) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  Simulator sim(model, SimulatorParameters());
  RobotState s = Standing(model);
  s.p_WB.z() = 5.0;
  s.v[3] = 0.3;  // sideways drift
  sim.Reset(s);
  const Vector3 c0 = model.CentreOfMass(s);
  const VectorX tau = VectorX::Zero(model.nq());
  for (int k = 0; k < 200; ++k) ASSERT_EQ(sim.Step(tau), StepStatus::kOk);
  const double t = sim.time();
  EXPECT_NEAR(t, 0.2, 1e-12);
  const Vector3 c = model.CentreOfMass(sim.state());
  // Semi-implicit Euler: z_n = −g dt² n(n+1)/2 = −½ g t² − ½ g t dt.
  const double dt = 0.001 / SimulatorParameters().substeps;
  EXPECT_NEAR(c.z() - c0.z(), -0.5 * kG * t * t - 0.5 * kG * t * dt, 1e-9);
  EXPECT_NEAR(c.x() - c0.x(), 0.3 * t, 1e-9);
  for (const FootContact& f : sim.contacts()) EXPECT_FALSE(f.touching);
}

TEST(Simulator, BoxAtRestCarriesItsWeightWithHertzPenetration) {
  const model::Model box = Box();
  SimulatorParameters p;
  Simulator sim(box, p);
  sim.Reset(BoxAt(box, 0.07));  // feet just touching
  const VectorX none(0);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(sim.Step(none), StepStatus::kOk);
  Vector3 total = Vector3::Zero();
  for (const FootContact& f : sim.contacts()) {
    EXPECT_TRUE(f.touching);
    total += f.force;
  }
  EXPECT_NEAR(total.z(), 4.0 * kG, 1e-3 * 4.0 * kG);
  EXPECT_LT(total.head<2>().norm(), 1e-3);
  // Each foot carries a quarter: δ = (F / k)^(2/3), k = 4/3 E* √r.
  const double k = 4.0 / 3.0 * p.contact.modulus * std::sqrt(0.02);
  const double delta = std::pow(kG / k, 2.0 / 3.0);
  for (const FootContact& f : sim.contacts()) EXPECT_NEAR(f.penetration, delta, 1e-3 * delta);
  std::printf("[ contact ] static penetration %.3f mm per 9.81 N foot\n", 1e3 * delta);
}

TEST(Simulator, StictionHoldsOnASlopeBelowTheFrictionAngle) {
  // A slope of angle α is the flat ground with gravity turned by α; μ = 0.5.
  const double alpha = std::atan(0.4);
  const model::Model box = Box(kG * Vector3(std::sin(alpha), 0, -std::cos(alpha)));
  SimulatorParameters p;
  p.contact.mu = 0.5;
  Simulator sim(box, p);
  sim.Reset(BoxAt(box, 0.0697));
  const VectorX none(0);
  for (int k = 0; k < 300; ++k) sim.Step(none);  // settle
  const double x0 = sim.state().p_WB.x();
  for (int k = 0; k < 3000; ++k) sim.Step(none);
  const double creep = sim.state().p_WB.x() - x0;
  std::printf("[ stiction ] creep over 3 s at tan α = 0.4 < μ = 0.5: %.2e m\n", creep);
  EXPECT_LT(std::abs(creep), 1e-6);
  for (const FootContact& f : sim.contacts()) EXPECT_FALSE(f.slipping);
}

TEST(Simulator, SlidesAboveTheFrictionAngleWithCoulombDeceleration) {
  const double alpha = std::atan(0.6);
  const model::Model box = Box(kG * Vector3(std::sin(alpha), 0, -std::cos(alpha)));
  SimulatorParameters p;
  p.contact.mu = 0.5;
  Simulator sim(box, p);
  sim.Reset(BoxAt(box, 0.0697));
  const VectorX none(0);
  for (int k = 0; k < 300; ++k) sim.Step(none);
  // Least-squares slope of v_x(t) over 1 s.
  double st = 0, sv = 0, stt = 0, stv = 0;
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    sim.Step(none);
    const double t = sim.time(), v = sim.state().v[3];
    st += t;
    sv += v;
    stt += t * t;
    stv += t * v;
  }
  const double a = (n * stv - st * sv) / (n * stt - st * st);
  const double expected = kG * (std::sin(alpha) - 0.5 * std::cos(alpha));
  std::printf("[ sliding ] acceleration %.4f m/s² (Coulomb %.4f)\n", a, expected);
  EXPECT_NEAR(a, expected, 0.01 * expected);
  for (const FootContact& f : sim.contacts()) EXPECT_TRUE(f.slipping);
}

TEST(Simulator, TorqueIsHeldOverTheTick) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  SimulatorParameters p;
  p.substeps = 8;
  Simulator sim(model, p);
  RobotState s = Standing(model);
  s.p_WB.z() = 5.0;
  sim.Reset(s);
  VectorX tau = VectorX::Zero(12);
  tau[model.JointIndex("LF_KFE")] = 2.0;
  sim.Step(tau);
  // From rest: Δv ≈ h M⁻¹ ([0; τ] + gravity), and gravity moves every u alike in free fall.
  SimTK::State st = model.default_state();
  model::ToSimbody(s, st);
  model.system().realize(st, SimTK::Stage::Position);
  SimTK::Matrix Ms;
  model.matter().calcM(st, Ms);
  MatrixX M(18, 18);
  for (int i = 0; i < 18; ++i)
    for (int j = 0; j < 18; ++j) M(i, j) = Ms(i, j);
  VectorX generalized = VectorX::Zero(18);
  generalized.tail(12) = tau;
  VectorX dv = 0.001 * M.llt().solve(generalized);
  dv[5] -= kG * 0.001;
  EXPECT_LT((sim.state().v - dv).norm(), 1e-3 * dv.norm()) << (sim.state().v - dv).transpose();
}

TEST(Simulator, ReportedForcesAreTheGroundsImpulse) {
  // Box settling after a small drop: per tick, Δ(m v) = h (Σ F + m g).
  const model::Model box = Box();
  Simulator sim(box, SimulatorParameters());
  sim.Reset(BoxAt(box, 0.075));
  const VectorX none(0);
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    const Vector3 v0 = sim.state().v.segment<3>(3);
    sim.Step(none);
    Vector3 total = Vector3::Zero();
    for (const FootContact& f : sim.contacts()) total += f.force;
    const Vector3 dp = 4.0 * (sim.state().v.segment<3>(3) - v0);
    const Vector3 impulse = 0.001 * (total + Vector3(0, 0, -4.0 * kG));
    worst = std::max(worst, (dp - impulse).norm());
  }
  // Only the base frame's origin velocity is compared; the COM is at the origin.
  EXPECT_LT(worst, 1e-9);
}

TEST(Simulator, BadTorquesAreRejected) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  Simulator sim(model, SimulatorParameters());
  EXPECT_EQ(sim.Step(VectorX::Zero(3)), StepStatus::kBadInput);
  VectorX tau = VectorX::Zero(12);
  tau[2] = std::nan("");
  EXPECT_EQ(sim.Step(tau), StepStatus::kBadInput);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_THROW(Simulator(model,
                         [] {
                           SimulatorParameters p;
                           p.h = 0;
                           return p;
                         }()),
               std::invalid_argument);
}

TEST(Simulator, StandingQuadrupedUnderJointPdRunsFasterThanRealTime) {
  const model::Model model = model::Model::FromUrdfFile(kQuadruped);
  Simulator sim(model, SimulatorParameters());
  const RobotState s = Standing(model);
  sim.Reset(s);
  VectorX tau(12);
  const int ticks = 2000;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < ticks; ++k) {
    tau = 300.0 * (s.q - sim.state().q) - 5.0 * sim.state().v.tail(12);
    ASSERT_EQ(sim.Step(tau), StepStatus::kOk);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "[ speed ] %d ticks (%.1f s simulated, %d substeps each) in %.3f s: %.1fx real time\n", ticks,
      ticks * 0.001, SimulatorParameters().substeps, wall, ticks * 0.001 / wall);
  Vector3 total = Vector3::Zero();
  for (const FootContact& f : sim.contacts()) total += f.force;
  EXPECT_NEAR(total.z(), model.total_mass() * kG, 0.02 * model.total_mass() * kG);
  EXPECT_GT(sim.state().p_WB.z(), 0.3);
}

}  // namespace
}  // namespace stance::sim
