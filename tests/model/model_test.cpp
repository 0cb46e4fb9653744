// Model: mass, centre of mass, kinematics and the q/v layout against hand
// calculations; the Simbody system's mass matrix.
#include "stance/model/model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "stance/model/simbody.hpp"
#include "stance/model/simbody_builder.hpp"

#include "robot_fixtures.hpp"

namespace stance::model {
namespace {

const std::string& kQuadruped = testing::kQuadrupedUrdf;
const std::string& kLarge = testing::kLargeQuadrupedUrdf;
const std::string& kForeign = testing::kForeignQuadrupedUrdf;

Model ForeignModel() {
  LoadOptions options;
  options.feet.links = {"LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"};
  options.feet.radius = 0.022;
  return Model::FromUrdfFile(kForeign, options);
}

RobotState RandomState(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState s = model.MakeRobotState();
  s.p_WB = Vector3(u(rng), u(rng), 0.5 + u(rng));
  s.q_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  for (Index k = 0; k < model.nq(); ++k) s.q[k] = u(rng);
  for (Index k = 0; k < model.nv(); ++k) s.v[k] = u(rng);
  return s;
}

MatrixX MassMatrix(const Model& model, const RobotState& robot) {
  SimTK::State s = model.default_state();
  ToSimbody(robot, s);
  model.system().realize(s, SimTK::Stage::Position);
  SimTK::Matrix M;
  model.matter().calcM(s, M);
  MatrixX out(M.nrow(), M.ncol());
  for (int i = 0; i < M.nrow(); ++i)
    for (int j = 0; j < M.ncol(); ++j) out(i, j) = M(i, j);
  return out;
}

TEST(Model, TotalMassAndCentreOfMassMatchHandCalculation) {
  const Model model = Model::FromUrdfFile(kQuadruped);
  EXPECT_NEAR(model.total_mass(), 8.0 + 4 * (0.6 + 1.0 + 0.25 + 0.05), 1e-12);
  // Legs straight down (q = 0): hips' COM 0.04 sideways (cancels), thigh COM
  // at z = −0.06, shank at −0.32, foot at −0.44; base COM at the origin.
  RobotState s = model.MakeRobotState();
  const double z = 4 * (1.0 * -0.06 + 0.25 * -0.32 + 0.05 * -0.44) / 15.6;
  EXPECT_TRUE(model.CentreOfMass(s).isApprox(Vector3(0, 0, z), 1e-12)) << model.CentreOfMass(s);
  // Moved and turned base: the COM moves with it.
  s.p_WB = Vector3(1, 2, 3);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Vector3::UnitX()));
  EXPECT_TRUE(model.CentreOfMass(s).isApprox(s.p_WB + s.q_WB * Vector3(0, 0, z), 1e-12));
}

TEST(Model, FootPositionsFollowTheJointAxesByHand) {
  const Model model = Model::FromUrdfFile(kQuadruped);
  RobotState s = model.MakeRobotState();
  const double haa = 0.2, hfe = 0.75, kfe = -1.5;
  const Index k = model.JointIndex("LF_HAA");
  s.q[k] = haa;
  s.q[k + 1] = hfe;
  s.q[k + 2] = kfe;
  // Hand: hip at (0.22, 0.09, 0); rotate about x by haa; HFE at +0.08 y; the
  // thigh and shank rotate about the (rotated) y axis; 0.22 each, then the foot.
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(haa, Vector3::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d Ry1 = Eigen::AngleAxisd(hfe, Vector3::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d Ry2 = Eigen::AngleAxisd(hfe + kfe, Vector3::UnitY()).toRotationMatrix();
  const Vector3 expected =
      Vector3(0.22, 0.09, 0) +
      Rx * (Vector3(0, 0.08, 0) + Ry1 * Vector3(0, 0, -0.22) + Ry2 * Vector3(0, 0, -0.22));
  const std::vector<Vector3> feet = model.FootCentres(s);
  const auto& d = model.description();
  for (std::size_t f = 0; f < d.feet.size(); ++f) {
    if (d.feet[f].link == "LF_foot") {
      EXPECT_TRUE(feet[f].isApprox(expected, 1e-12)) << feet[f];
    }
  }
}

TEST(Model, NegativeAxisTurnsTheOtherWay) {
  // quadruped_large: right legs have axis (0 −1 0): q = +a there mirrors q = −a on the left.
  const Model model = Model::FromUrdfFile(kLarge);
  RobotState s = model.MakeRobotState();
  s.q[model.JointIndex("FL_thigh_joint")] = 0.5;
  s.q[model.JointIndex("FR_thigh_joint")] = -0.5;
  const std::vector<Vector3> feet = model.FootCentres(s);
  const auto& d = model.description();
  Vector3 fl, fr;
  for (std::size_t f = 0; f < d.feet.size(); ++f) {
    if (d.feet[f].link == "FL_foot") fl = feet[f];
    if (d.feet[f].link == "FR_foot") fr = feet[f];
  }
  EXPECT_NEAR(fl.x(), fr.x(), 1e-12);
  EXPECT_NEAR(fl.z(), fr.z(), 1e-12);
  EXPECT_NEAR(fl.y(), -fr.y(), 1e-12);
  EXPECT_LT(fl.x(), 0.30 - 0.1);  // positive pitch about +y swings the foot backwards
}

TEST(Model, BaseVelocityIsAngularThenLinearInWorld) {
  const Model model = Model::FromUrdfFile(kQuadruped);
  RobotState robot = model.MakeRobotState();
  robot.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()));
  robot.p_WB = Vector3(0.1, -0.2, 0.4);
  robot.v.head<3>() = Vector3(0.3, -0.1, 0.2);      // ω_WB in W
  robot.v.segment<3>(3) = Vector3(1.0, 2.0, -0.5);  // v_WBo in W
  SimTK::State s = model.default_state();
  ToSimbody(robot, s);
  model.system().realize(s, SimTK::Stage::Velocity);
  const SimTK::MobilizedBody& base = model.mobilized_body(0);
  EXPECT_TRUE(ToEigen(base.getBodyAngularVelocity(s)).isApprox(robot.v.head<3>(), 1e-12));
  EXPECT_TRUE(ToEigen(base.getBodyOriginVelocity(s)).isApprox(robot.v.segment<3>(3), 1e-12));
  RobotState back;
  FromSimbody(s, back);
  EXPECT_TRUE(back.v.isApprox(robot.v));
  EXPECT_TRUE(back.p_WB.isApprox(robot.p_WB));
  EXPECT_NEAR(std::abs(back.q_WB.dot(robot.q_WB)), 1.0, 1e-12);
}

TEST(Model, MassMatrixIsSymmetricPositiveDefiniteEverywhere) {
  std::mt19937 rng(20240601);
  std::vector<Model> models;
  models.push_back(Model::FromUrdfFile(kQuadruped));
  models.push_back(Model::FromUrdfFile(kLarge));
  models.push_back(ForeignModel());
  for (const Model& model : models) {
    for (int trial = 0; trial < 20; ++trial) {
      const MatrixX M = MassMatrix(model, RandomState(model, rng));
      ASSERT_EQ(M.rows(), model.nv());
      EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm()) << model.name();
      const Eigen::LLT<MatrixX> llt(M);
      EXPECT_EQ(llt.info(), Eigen::Success) << model.name();
      // The base's linear block is the total mass.
      const Matrix3 linear = M.block<3, 3>(3, 3);
      EXPECT_TRUE(linear.isApprox(model.total_mass() * Matrix3::Identity(), 1e-12));
    }
  }
}

TEST(Model, LimitsVectorsFollowJointOrder) {
  const Model model = Model::FromUrdfFile(kQuadruped);
  ASSERT_EQ(model.effort_limits().size(), 12);
  EXPECT_DOUBLE_EQ(model.effort_limits()[model.JointIndex("LF_KFE")], 35.0);
  EXPECT_DOUBLE_EQ(model.effort_limits()[model.JointIndex("LF_HAA")], 25.0);
  EXPECT_DOUBLE_EQ(model.lower_limits()[model.JointIndex("LH_KFE")], -2.7);
  EXPECT_DOUBLE_EQ(model.velocity_limits()[0], 20.0);
}

TEST(Model, ForeignStyleRobotBuilds) {
  const Model model = ForeignModel();
  EXPECT_EQ(model.nv(), 19);
  EXPECT_EQ(model.num_feet(), 4);
  EXPECT_NEAR(model.total_mass(), 21.801, 1e-9);
}

TEST(Model, SimbodyAcceptsRepairedInertias) {
  // Each test robot of tests/data/import with repairs: Simbody's own inertia
  // checks (its MassProperties) pass, and M stays symmetric positive definite.
  std::mt19937 rng(15);
  for (const char* name : {"placeholder_root", "sensor_frames", "non_pd_link", "triangle_miss"}) {
    const Model model = Model::FromUrdfFile(
        testing::SourcePath("tests/data/import/" + std::string(name) + ".urdf"));
    EXPECT_FALSE(model.description().repairs.empty()) << name;
    for (int trial = 0; trial < 10; ++trial) {
      const MatrixX M = MassMatrix(model, RandomState(model, rng));
      EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm()) << name;
      EXPECT_EQ(Eigen::LLT<MatrixX>(M).info(), Eigen::Success) << name;
      const Matrix3 linear = M.block<3, 3>(3, 3);
      EXPECT_TRUE(linear.isApprox(model.total_mass() * Matrix3::Identity(), 1e-12));
    }
  }
  // The far-off thighs, repaired under a looser bound, build too.
  LoadOptions options;
  options.max_repair_change = 0.5;
  const Model loose =
      Model::FromUrdfFile(testing::SourcePath("tests/data/import/beyond_bound.urdf"), options);
  EXPECT_EQ(Eigen::LLT<MatrixX>(MassMatrix(loose, RandomState(loose, rng))).info(), Eigen::Success);
}

}  // namespace
}  // namespace stance::model
