// URDF → RobotDescription: the robots in the repository, a foreign-style
// file, massless links, and malformed input that must name the element.
#include "stance/model/robot_description.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "robot_fixtures.hpp"

namespace stance::model {
namespace {

const std::string& kQuadruped = testing::kQuadrupedUrdf;
const std::string& kLarge = testing::kLargeQuadrupedUrdf;
const std::string& kForeign = testing::kForeignQuadrupedUrdf;

/// A small valid robot: base + one revolute leg with a sphere foot; `extra`
/// is pasted inside <robot>.
std::string TinyUrdf(
    const std::string& extra = "", const std::string& joint_type = "revolute",
    const std::string& limit = "<limit lower=\"-1\" upper=\"1\" effort=\"5\" velocity=\"3\"/>") {
  return R"(<?xml version="1.0"?>
<robot name="tiny">
  <link name="base">
    <inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j1" type=")" +
         joint_type + R"(">
    <parent link="base"/><child link="leg"/>
    <origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/>)" +
         limit + R"(
  </joint>
  <link name="leg">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0001"/></inertial>
    <collision><origin xyz="0 0 -0.2"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>)" +
         extra + R"(
</robot>)";
}

/// Expects ParseUrdfString to throw a ModelError whose message contains every
/// string in `needles`.
void ExpectError(const std::string& xml, std::initializer_list<std::string> needles,
                 const LoadOptions& options = {}) {
  try {
    ParseUrdfString(xml, "bad.urdf", options);
    FAIL() << "no ModelError for:\n" << xml;
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.urdf"), std::string::npos) << what;
    for (const std::string& needle : needles) {
      EXPECT_NE(what.find(needle), std::string::npos) << "'" << needle << "' not in: " << what;
    }
  }
}

TEST(RobotDescription, OwnQuadrupedHasTwelveJointsInDepthFirstNameOrder) {
  const RobotDescription d = ParseUrdfFile(kQuadruped);
  ASSERT_EQ(d.nq(), 12);
  EXPECT_EQ(d.nv(), 18);
  ASSERT_EQ(d.bodies.size(), 13u);
  const char* expected[] = {"LF_HAA", "LF_HFE", "LF_KFE", "LH_HAA", "LH_HFE", "LH_KFE",
                            "RF_HAA", "RF_HFE", "RF_KFE", "RH_HAA", "RH_HFE", "RH_KFE"};
  for (int k = 0; k < 12; ++k) {
    EXPECT_EQ(d.joints[static_cast<std::size_t>(k)].name, expected[k]);
    // joints[k] moves bodies[k + 1], whose link is the joint's child.
    EXPECT_EQ(d.bodies[static_cast<std::size_t>(k + 1)].link,
              d.joints[static_cast<std::size_t>(k)].child_link);
  }
  EXPECT_EQ(d.bodies[0].link, "base");
}

TEST(RobotDescription, LimitsAreKept) {
  const RobotDescription d = ParseUrdfFile(kQuadruped);
  const JointDescription& knee = d.joints[static_cast<std::size_t>(d.FindJoint("RH_KFE"))];
  EXPECT_EQ(knee.type, JointType::kRevolute);
  EXPECT_DOUBLE_EQ(knee.lower, -2.7);
  EXPECT_DOUBLE_EQ(knee.upper, -0.3);
  EXPECT_DOUBLE_EQ(knee.effort_limit, 35.0);
  EXPECT_DOUBLE_EQ(knee.velocity_limit, 20.0);
  EXPECT_TRUE(knee.axis_J.isApprox(Vector3::UnitY()));
}

TEST(RobotDescription, FixedChildrenAreMergedAndTheirFramesKept) {
  const RobotDescription d = ParseUrdfFile(kQuadruped);
  // Shank (0.25 kg, COM 0.10 below the knee) + foot (0.05 kg, 0.22 below).
  const Index knee = d.FindJoint("LF_KFE");
  const BodyDescription& shank = d.bodies[static_cast<std::size_t>(knee + 1)];
  EXPECT_NEAR(shank.mass, 0.30, 1e-12);
  EXPECT_NEAR(shank.com_B.z(), (0.25 * -0.10 + 0.05 * -0.22) / 0.30, 1e-12);
  // Parallel axis: Ixx about the merged COM.
  const double c = shank.com_B.z();
  const double ixx =
      0.0010 + 0.25 * std::pow(-0.10 - c, 2) + 0.000008 + 0.05 * std::pow(-0.22 - c, 2);
  EXPECT_NEAR(shank.inertia_com_B(0, 0), ixx, 1e-12);
  const LinkFrame* foot = d.FindLink("LF_foot");
  ASSERT_NE(foot, nullptr);
  EXPECT_EQ(foot->body, knee + 1);
  EXPECT_TRUE(foot->X_BL.translation().isApprox(Vector3(0, 0, -0.22)));
  const LinkFrame* imu = d.FindLink("imu_link");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->body, 0);
  EXPECT_NEAR(d.TotalMass(), 15.6, 1e-12);
}

TEST(RobotDescription, FeetFoundFromCollisionSpheresOnTerminalBodies) {
  const RobotDescription d = ParseUrdfFile(kQuadruped);
  ASSERT_EQ(d.feet.size(), 4u);
  for (const FootDescription& f : d.feet) {
    EXPECT_NE(f.link.find("_foot"), std::string::npos) << f.link;
    EXPECT_DOUBLE_EQ(f.radius, 0.02);
    EXPECT_TRUE(f.p_BC.isApprox(Vector3(0, 0, -0.22)));
    EXPECT_EQ(d.bodies[static_cast<std::size_t>(f.body)].link.substr(3), "shank");
  }
}

TEST(RobotDescription, NamedFeetAndRadiusOverride) {
  LoadOptions options;
  options.feet.links = {"RF_foot", "LF_foot"};
  options.feet.radius = 0.03;
  const RobotDescription d = ParseUrdfFile(kQuadruped, options);
  ASSERT_EQ(d.feet.size(), 2u);
  EXPECT_EQ(d.feet[0].link, "RF_foot");
  EXPECT_DOUBLE_EQ(d.feet[0].radius, 0.03);
}

TEST(RobotDescription, ForeignStyleFileLoadsUnchanged) {
  LoadOptions options;
  options.feet.links = {"LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"};
  options.feet.radius = 0.022;
  const RobotDescription d = ParseUrdfFile(kForeign, options);
  EXPECT_EQ(d.name, "foreign_dog");
  EXPECT_EQ(d.nq(), 13);  // 12 legs + the lidar's continuous joint
  EXPECT_EQ(d.bodies[0].link, "base_footprint");
  EXPECT_NEAR(d.TotalMass(), 3.0 + 7.0 + 2.0 + 4 * (0.8 + 0.1 + 1.2 + 0.3 + 0.05) + 1e-3, 1e-9);
  // Every link has a frame, even the optical frames behind three fixed joints.
  EXPECT_EQ(d.frames.size(), 3u + 1u + 11u + 1u + 4u * 9u);
  const LinkFrame* optical = d.FindLink("camera_depth_optical_frame");
  ASSERT_NE(optical, nullptr);
  EXPECT_EQ(optical->body, 0);
  // The massless lidar rotor on its continuous joint is regularized.
  ASSERT_EQ(d.regularized_bodies.size(), 1u);
  EXPECT_EQ(d.regularized_bodies[0], "lidar_rotor");
  const JointDescription& spin =
      d.joints[static_cast<std::size_t>(d.FindJoint("lidar_spin_joint"))];
  EXPECT_EQ(spin.type, JointType::kContinuous);
  EXPECT_TRUE(std::isinf(spin.lower) && std::isinf(spin.upper) && std::isinf(spin.effort_limit));
  // The rotated HFE frame: axis x of the yawed frame is the base's y.
  const JointDescription& hfe = d.joints[static_cast<std::size_t>(d.FindJoint("LF_HFE"))];
  EXPECT_TRUE((hfe.X_PJ.linear() * hfe.axis_J).isApprox(Vector3::UnitY(), 1e-9));
  // Feet sit at the FOOT links, 0.25 below the knee.
  for (const FootDescription& f : d.feet) EXPECT_NEAR(f.p_BC.norm(), 0.25, 1e-12);
}

TEST(RobotDescription, WorldLinkWithFloatingJointIsDropped) {
  const std::string xml = TinyUrdf(R"(
  <link name="world"/>
  <joint name="float" type="floating"><parent link="world"/><child link="base"/></joint>)");
  const RobotDescription d = ParseUrdfString(xml, "world.urdf");
  EXPECT_EQ(d.bodies[0].link, "base");
  EXPECT_EQ(d.FindLink("world"), nullptr);
  EXPECT_FALSE(d.warnings.empty());
}

TEST(RobotDescription, MasslessLeafLinkOnMovingJointGetsTinySphere) {
  const std::string xml = TinyUrdf(R"(
  <joint name="sensor_joint" type="continuous"><parent link="base"/><child link="spinner"/><axis xyz="0 0 1"/></joint>
  <link name="spinner"/>)");
  LoadOptions options;
  const RobotDescription d = ParseUrdfString(xml, "massless.urdf", options);
  const Index k = d.FindJoint("sensor_joint");
  ASSERT_GE(k, 0);
  const BodyDescription& b = d.bodies[static_cast<std::size_t>(k + 1)];
  EXPECT_TRUE(b.regularized);
  EXPECT_DOUBLE_EQ(b.mass, options.massless_mass);
  EXPECT_NEAR(b.inertia_com_B(2, 2),
              0.4 * options.massless_mass * std::pow(options.massless_radius, 2), 1e-18);
  EXPECT_EQ(d.regularized_bodies.size(), 1u);
}

TEST(RobotDescription, MasslessLinksBehindFixedJointsChangeNothing) {
  const std::string xml = TinyUrdf(R"(
  <joint name="f1" type="fixed"><parent link="leg"/><child link="frame_a"/><origin xyz="0 0 -0.3"/></joint>
  <link name="frame_a"/>)");
  const RobotDescription d = ParseUrdfString(xml, "frames.urdf");
  EXPECT_TRUE(d.regularized_bodies.empty());
  EXPECT_NEAR(d.TotalMass(), 2.5, 1e-12);
  EXPECT_EQ(d.FindLink("frame_a")->body, 1);
}

TEST(RobotDescriptionErrors, MissingFileNamesTheFile) {
  try {
    ParseUrdfFile("/nonexistent/robot.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

TEST(RobotDescriptionErrors, NotXml) {
  ExpectError("<robot name='x'><link name=", {"not a valid URDF"});
}

TEST(RobotDescriptionErrors, JointWithUnknownChildNamesIt) {
  ExpectError(
      TinyUrdf(
          R"(<joint name="dangling" type="fixed"><parent link="base"/><child link="ghost"/></joint>)"),
      {"ghost"});
}

TEST(RobotDescriptionErrors, NegativeMassNamesTheLink) {
  ExpectError(
      TinyUrdf(R"(<joint name="f" type="fixed"><parent link="base"/><child link="heavy"/></joint>
  <link name="heavy"><inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)"),
      {"link 'heavy'", "mass"});
}

TEST(RobotDescriptionErrors, ImpossibleInertiaNamesTheLink) {
  ExpectError(
      TinyUrdf(R"(<joint name="f" type="fixed"><parent link="base"/><child link="odd"/></joint>
  <link name="odd"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="1"/></inertial></link>)"),
      {"link 'odd'", "triangle"});
}

TEST(RobotDescriptionErrors, PlanarJointIsUnsupported) {
  ExpectError(TinyUrdf("", "planar"), {"joint 'j1'", "planar"});
}

TEST(RobotDescriptionErrors, FloatingJointInsideTheTreeIsUnsupported) {
  ExpectError(TinyUrdf("", "floating"), {"joint 'j1'", "floating"});
}

TEST(RobotDescriptionErrors, InvertedLimitsNameTheJoint) {
  ExpectError(TinyUrdf("", "revolute", R"(<limit lower="1" upper="-1" effort="5" velocity="3"/>)"),
              {"joint 'j1'", "lower"});
}

TEST(RobotDescriptionErrors, RevoluteWithoutLimitNamesTheJoint) {
  ExpectError(TinyUrdf("", "revolute", ""), {"j1"});
}

TEST(RobotDescriptionErrors, FixedToWorldIsRejected) {
  ExpectError(
      TinyUrdf(
          R"(<link name="world"/><joint name="bolt" type="fixed"><parent link="world"/><child link="base"/></joint>)"),
      {"joint 'bolt'", "floating base"});
}

TEST(RobotDescriptionErrors, UnknownFootLinkIsNamed) {
  LoadOptions options;
  options.feet.links = {"paw"};
  options.feet.radius = 0.02;
  ExpectError(TinyUrdf(), {"link 'paw'", "not found"}, options);
}

TEST(RobotDescriptionErrors, FootWithoutSphereNeedsARadius) {
  LoadOptions options;
  options.feet.links = {"base"};
  ExpectError(TinyUrdf(), {"link 'base'", "radius"}, options);
}

TEST(RobotDescriptionErrors, NoFeetAtAll) {
  const std::string xml = R"(<robot name="nofeet"><link name="base">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>)";
  ExpectError(xml, {"no foot contacts"});
}

}  // namespace
}  // namespace stance::model
