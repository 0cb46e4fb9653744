// URDF → RobotDescription: the robots in the repository, a foreign-style
// file, massless links, and malformed input that must name the element.
#include "stance/model/robot_description.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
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

// A damaged file's denormal mass (4.9e-324 kg on a leg link) made Simbody
// find the body's inertia NaN, an "internal error" of stance-stand
// (deploy/fuzz-programs --program stand-urdf --seed 3, 2026-12-24): such a
// mass is taken as 0, as a massless link is, and said so.
TEST(RobotDescription, AMassBelowANanogramIsTakenAsMasslessWithAWarning) {
  const RobotDescription d = ParseUrdfString(
      TinyUrdf(R"(<joint name="f" type="revolute"><parent link="base"/><child link="dust"/><axis xyz="0 0 1"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>
  <link name="dust"><inertial><mass value="4.9e-324"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>)"),
      "dust.urdf");
  ASSERT_EQ(d.regularized_bodies.size(), 1u);
  EXPECT_EQ(d.regularized_bodies[0], "dust");
  bool warned = false;
  for (const std::string& w : d.warnings) {
    warned = warned || (w.find("link 'dust'") != std::string::npos &&
                        w.find("taken as 0") != std::string::npos);
  }
  EXPECT_TRUE(warned);
}

TEST(RobotDescriptionErrors, ImpossibleInertiaNamesTheLink) {
  ExpectError(
      TinyUrdf(R"(<joint name="f" type="fixed"><parent link="base"/><child link="odd"/></joint>
  <link name="odd"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="1"/></inertial></link>)"),
      {"link 'odd'", "triangle"});
}

// Finite but absurd mass properties (damaged files, deploy/fuzz-programs):
// refused by name before Simbody sees them (it threw its own exception, an
// "internal error" of stance-stand, on 21 of 6325 mutated URDFs).
TEST(RobotDescriptionErrors, AbsurdInertiaAndOffsetsNameTheLink) {
  ExpectError(
      TinyUrdf(R"(<joint name="f" type="fixed"><parent link="base"/><child link="huge"/></joint>
  <link name="huge"><inertial><mass value="1"/><inertia ixx="1e308" ixy="0" ixz="0" iyy="1e308" iyz="0" izz="1e308"/></inertial></link>)"),
      {"link 'huge'", "inertia entry", "beyond"});
  ExpectError(
      TinyUrdf(R"(<joint name="f" type="fixed"><parent link="base"/><child link="far"/></joint>
  <link name="far"><inertial><origin xyz="0 1e5 0"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)"),
      {"link 'far' <inertial>", "1000 m"});
  // A joint's origin far away (a damaged file's 1.8e308 gave Simbody a NaN
  // inertia, "internal error", in deploy/fuzz-programs 2026-12-24).
  ExpectError(
      TinyUrdf(R"(<joint name="f" type="fixed"><parent link="base"/><child link="away"/><origin xyz="1.7976931348623157e308 0 0"/></joint>
  <link name="away"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)"),
      {"joint 'f' <origin>", "1000 m"});
  // Far through two fixed joints of 900 m each: the centre of mass is far
  // from its body's frame.
  ExpectError(
      TinyUrdf(R"(<joint name="f1" type="fixed"><parent link="base"/><child link="mid"/><origin xyz="900 0 0"/></joint>
  <link name="mid"/>
  <joint name="f2" type="fixed"><parent link="mid"/><child link="away"/><origin xyz="900 0 0"/></joint>
  <link name="away"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)"),
      {"link 'away' <inertial>", "centre of mass"});
  ExpectError(
      TinyUrdf(R"(<joint name="f" type="fixed"><parent link="base"/><child link="dense"/></joint>
  <link name="dense"><inertial><mass value="1e9"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)"),
      {"link 'dense'", "mass"});
}

TEST(RobotDescriptionErrors, ANameThatIsNotUtf8IsRefusedWithItsOffset) {
  // A damaged robot name (deploy/fuzz-programs 2026-12-24): stance-stand
  // printed it and its result JSON threw, "terminate called".
  std::string urdf = TinyUrdf("");
  const std::size_t at = urdf.find("name=\"") + 6;
  urdf.insert(at, "\xff");
  ExpectError(urdf, {"not UTF-8 text: byte 0xff at offset " + std::to_string(at)});
  std::string overlong = TinyUrdf("");
  overlong.insert(at, "\xc0\xaf");  // '/' in two bytes: not UTF-8 either
  ExpectError(overlong, {"not UTF-8 text: byte 0xc0"});
  std::string accented = TinyUrdf("");
  accented.insert(at, "\xc3\xa9");  // 'é': fine
  EXPECT_NO_THROW(ParseUrdfString(accented, "a.urdf"));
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

// --- Robots as published (issue 15): tests/data/import, one defect each ---

std::string ImportUrdf(const std::string& name) {
  return testing::SourcePath("tests/data/import/" + name + ".urdf");
}

/// Σ of the <mass> values of the file's links [kg]: what the description must keep.
double FileMass(const std::string& path) {
  std::ifstream file(path);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  double m = 0.0;
  for (std::size_t at = text.find("<mass value=\""); at != std::string::npos;
       at = text.find("<mass value=\"", at + 1)) {
    m += std::stod(text.substr(at + 13));
  }
  return m;
}

const ModelRepair* FindRepair(const RobotDescription& d, const std::string& link) {
  for (const ModelRepair& r : d.repairs) {
    if (r.link == link) return &r;
  }
  return nullptr;
}

bool Physical(const Matrix3& I) {
  const Vector3 ev = Eigen::SelfAdjointEigenSolver<Matrix3>(I).eigenvalues();
  return ev(0) > 0.0 && ev(0) + ev(1) >= ev(2) * (1.0 - 1e-12);
}

/// Total mass kept to the last bit of the file's sum, every body physical,
/// and the whole-body inertia about the COM within 1 % of the file's.
void ExpectRepairsArePhysicalAndSmall(const RobotDescription& d, const std::string& path) {
  EXPECT_NEAR(d.TotalMass(), FileMass(path), 1e-12);
  for (const BodyDescription& b : d.bodies) EXPECT_TRUE(Physical(b.inertia_com_B)) << b.link;
  const Matrix3 before = testing::WholeBodyInertia(testing::Unrepaired(d));
  const Matrix3 after = testing::WholeBodyInertia(d);
  EXPECT_LT((after - before).norm(), 0.01 * before.norm());
  for (const ModelRepair& r : d.repairs) {
    EXPECT_GE(r.relative_change, 0.0);
    EXPECT_FALSE(r.what.empty());
  }
}

TEST(RobotDescriptionImport, PlaceholderRootBecomesAPointMassOfTheTrunk) {
  const std::string path = ImportUrdf("placeholder_root");
  const RobotDescription d = ParseUrdfFile(path);
  // The 1e-6 kg root is the body's frame; the trunk's inertia is the body's.
  EXPECT_EQ(d.bodies[0].link, "base");
  ASSERT_EQ(d.repairs.size(), 1u);
  EXPECT_EQ(d.repairs[0].kind, RepairKind::kPointMass);
  EXPECT_EQ(d.repairs[0].link, "base");
  // 1e-6 in all six entries, dropped: the body's inertia is the trunk's box.
  EXPECT_TRUE(d.repairs[0].delta_inertia_B.isApprox(-1e-6 * Matrix3::Ones(), 1e-12));
  const Matrix3 trunk = Vector3(0.05625, 0.13625, 0.17).asDiagonal();
  EXPECT_TRUE(d.bodies[0].inertia_com_B.isApprox(trunk, 1e-12)) << d.bodies[0].inertia_com_B;
  EXPECT_FALSE(d.warnings.empty());
  ExpectRepairsArePhysicalAndSmall(d, path);
}

TEST(RobotDescriptionImport, LightSensorFramesArePointMassesAndMasslessOnesFrames) {
  const std::string path = ImportUrdf("sensor_frames");
  const RobotDescription d = ParseUrdfFile(path);
  // The 4 g camera (not positive definite) and the 1 g lidar (1e-6 everywhere).
  ASSERT_EQ(d.repairs.size(), 2u);
  EXPECT_NE(FindRepair(d, "camera_link"), nullptr);
  EXPECT_NE(FindRepair(d, "lidar_link"), nullptr);
  for (const ModelRepair& r : d.repairs) {
    EXPECT_EQ(r.kind, RepairKind::kPointMass);
    EXPECT_EQ(r.body, "trunk");
    EXPECT_LT(r.relative_change, 1e-4);
  }
  EXPECT_EQ(d.FindLink("camera_optical_frame")->body, 0);
  EXPECT_EQ(d.FindLink("imu_link")->body, 0);
  EXPECT_TRUE(d.regularized_bodies.empty());
  ExpectRepairsArePhysicalAndSmall(d, path);
}

TEST(RobotDescriptionImport, NonPositiveDefiniteThighIsReplacedByTheNearestValidInertia) {
  const std::string path = ImportUrdf("non_pd_link");
  const RobotDescription d = ParseUrdfFile(path);
  ASSERT_EQ(d.repairs.size(), 4u);  // one per thigh
  const ModelRepair* r = FindRepair(d, "LF_thigh");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->kind, RepairKind::kInertia);
  EXPECT_NE(r->what.find("positive semidefinite"), std::string::npos) << r->what;
  // The file's inertia: Ixx = Iyy = 4.8e-4, Ixy = 5e-4 (moments -2e-5, 9.8e-4), Izz = 1e-3.
  const BodyDescription& thigh = d.bodies[static_cast<std::size_t>(d.FindJoint("LF_HFE") + 1)];
  Matrix3 file;
  file << 4.8e-4, 5e-4, 0, 5e-4, 4.8e-4, 0, 0, 0, 1e-3;
  EXPECT_TRUE((thigh.inertia_com_B - r->delta_inertia_B).isApprox(file, 1e-12));
  // Nearest valid: no valid inertia with the same axes is closer (sampled).
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(file);
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(0.0, 1.2e-3);
  for (int i = 0; i < 2000; ++i) {
    const Vector3 lambda(u(rng), u(rng), u(rng));
    const Matrix3 candidate =
        eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
    if (!Physical(candidate)) continue;
    EXPECT_GE((candidate - file).norm(), r->delta_inertia_B.norm() * (1.0 - 1e-9));
  }
  EXPECT_NEAR(r->relative_change, r->delta_inertia_B.norm() / file.norm(), 1e-12);
  EXPECT_LT(r->relative_change, 0.03);
  ExpectRepairsArePhysicalAndSmall(d, path);
}

TEST(RobotDescriptionImport, TriangleMissOfFourPercentIsRepairedWithAxesKept) {
  const std::string path = ImportUrdf("triangle_miss");
  const RobotDescription d = ParseUrdfFile(path);
  ASSERT_EQ(d.repairs.size(), 4u);
  const ModelRepair* r = FindRepair(d, "RH_thigh");
  ASSERT_NE(r, nullptr);
  EXPECT_NE(r->what.find("triangle"), std::string::npos) << r->what;
  const BodyDescription& thigh = d.bodies[static_cast<std::size_t>(d.FindJoint("RH_HFE") + 1)];
  // Diagonal in the file, so the repaired one stays diagonal (axes kept);
  // the 4e-5 kg·m² miss is shared equally: each moment moves by a third.
  const Matrix3& I = thigh.inertia_com_B;
  EXPECT_NEAR(I(0, 1), 0.0, 1e-15);
  EXPECT_NEAR(I(0, 2), 0.0, 1e-15);
  EXPECT_NEAR(I(1, 2), 0.0, 1e-15);
  EXPECT_NEAR(I(0, 0), 1.0e-3 - 4e-5 / 3, 1e-15);
  EXPECT_NEAR(I(1, 1), 5.6e-4 + 4e-5 / 3, 1e-15);
  EXPECT_NEAR(I(2, 2), 4.0e-4 + 4e-5 / 3, 1e-15);
  EXPECT_NEAR(I(1, 1) + I(2, 2), I(0, 0), 1e-15);
  EXPECT_NEAR(r->moment_change, (4e-5 / 3) / 1e-3, 1e-9);
  ExpectRepairsArePhysicalAndSmall(d, path);
}

TEST(RobotDescriptionImport, NonPhysicalLinkInsideAValidBodyIsAcceptedUnchanged) {
  // A non-positive-definite 0.2 kg cover welded to the 2 kg base: the body is
  // physical, so nothing is repaired and the sum is the file's.
  const std::string xml = TinyUrdf(R"(
  <joint name="f" type="fixed"><parent link="base"/><child link="cover"/></joint>
  <link name="cover"><inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="2e-4" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>)");
  const RobotDescription d = ParseUrdfString(xml, "cover.urdf");
  EXPECT_TRUE(d.repairs.empty());
  Matrix3 expected = 0.01 * Matrix3::Identity();
  expected(0, 0) += 1e-4;
  expected(1, 1) += 1e-4;
  expected(2, 2) += 1e-4;
  expected(0, 1) = expected(1, 0) = 2e-4;
  EXPECT_TRUE(d.bodies[0].inertia_com_B.isApprox(expected, 1e-12));
}

TEST(RobotDescriptionImport, ContinuousJointsWithoutLimitsLoad) {
  const RobotDescription d = ParseUrdfFile(ImportUrdf("continuous_knees"));
  const JointDescription& knee = d.joints[static_cast<std::size_t>(d.FindJoint("LF_KFE"))];
  EXPECT_EQ(knee.type, JointType::kContinuous);
  EXPECT_TRUE(std::isinf(knee.lower) && std::isinf(knee.upper));
  EXPECT_TRUE(std::isinf(knee.effort_limit) && std::isinf(knee.velocity_limit));
  EXPECT_TRUE(d.repairs.empty());
}

TEST(RobotDescriptionImport, MeshFeetNeedARadiusAndTheErrorSaysSo) {
  try {
    ParseUrdfFile(ImportUrdf("mesh_feet"));
    FAIL();
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mesh_feet.urdf"), std::string::npos) << what;
    EXPECT_NE(what.find("no foot contacts"), std::string::npos) << what;
    EXPECT_NE(what.find("'LF_foot'"), std::string::npos) << what;
    EXPECT_NE(what.find("feet.radius"), std::string::npos) << what;
    EXPECT_NE(what.find("--foot-radius"), std::string::npos) << what;
  }
  // With the radius: a sphere at each leaf link's origin, the foot links.
  LoadOptions options;
  options.feet.radius = 0.02;
  const RobotDescription d = ParseUrdfFile(ImportUrdf("mesh_feet"), options);
  ASSERT_EQ(d.feet.size(), 4u);
  for (const FootDescription& f : d.feet) {
    EXPECT_NE(f.link.find("_foot"), std::string::npos) << f.link;
    EXPECT_TRUE(f.p_BC.isApprox(Vector3(0, 0, -0.2)));
    EXPECT_DOUBLE_EQ(f.radius, 0.02);
  }
}

TEST(RobotDescriptionImport, FootCentreOptionPlacesTheSphereInTheFootLinkFrame) {
  // Box-shank feet (the foot is the shank's far end, not its origin).
  LoadOptions options;
  options.feet.links = {"LF_shank", "RF_shank"};
  options.feet.radius = 0.015;
  options.feet.centre = Vector3(0.0, 0.0, -0.2);
  const RobotDescription d = ParseUrdfFile(ImportUrdf("mesh_feet"), options);
  ASSERT_EQ(d.feet.size(), 2u);
  EXPECT_TRUE(d.feet[0].p_BC.isApprox(Vector3(0, 0, -0.2)));
  EXPECT_DOUBLE_EQ(d.feet[1].radius, 0.015);
  // Same sphere as the foot link's origin gives.
  LoadOptions at_foot;
  at_foot.feet.links = {"LF_foot"};
  at_foot.feet.radius = 0.015;
  EXPECT_TRUE(
      ParseUrdfFile(ImportUrdf("mesh_feet"), at_foot).feet[0].p_BC.isApprox(d.feet[0].p_BC));
}

TEST(RobotDescriptionImport, RepairBeyondTheBoundIsAnErrorNamingTheLink) {
  // Moments 1e-4, 1e-4, 1e-3: the nearest valid inertia is 46 % away.
  try {
    ParseUrdfFile(ImportUrdf("beyond_bound"));
    FAIL();
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("beyond_bound.urdf"), std::string::npos) << what;
    EXPECT_EQ(e.element().find("_thigh'"), e.element().size() - 7) << e.element();
    EXPECT_NE(what.find("triangle"), std::string::npos) << what;
    EXPECT_NE(what.find("repair bound"), std::string::npos) << what;
  }
  // A looser bound repairs it.
  LoadOptions options;
  options.max_repair_change = 0.5;
  const RobotDescription d = ParseUrdfFile(ImportUrdf("beyond_bound"), options);
  ASSERT_EQ(d.repairs.size(), 4u);
  EXPECT_NEAR(d.repairs[0].relative_change, 0.457, 1e-3);
}

TEST(RobotDescriptionImport, StrictPolicyRefusesWhatRepairWouldFix) {
  LoadOptions options;
  options.inertia_policy = InertiaPolicy::kStrict;
  for (const char* name : {"non_pd_link", "triangle_miss"}) {
    try {
      ParseUrdfFile(ImportUrdf(name), options);
      FAIL() << name;
    } catch (const ModelError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string(name) + ".urdf"), std::string::npos) << what;
      EXPECT_NE(what.find("_thigh'"), std::string::npos) << what;
      EXPECT_NE(what.find("strict"), std::string::npos) << what;
    }
  }
  // Point masses are import rules, not repairs: strict loads these.
  EXPECT_EQ(ParseUrdfFile(ImportUrdf("placeholder_root"), options).repairs.size(), 1u);
  EXPECT_EQ(ParseUrdfFile(ImportUrdf("sensor_frames"), options).repairs.size(), 2u);
}

TEST(RobotDescriptionImport, LightBodyOnItsOwnJointKeepsItsInertiaRepairedWithoutBound) {
  // A 1e-6 kg rotor with 1e-6 in all six entries on a continuous joint: the
  // body itself is light, so its inertia is kept (a point mass would leave its
  // axis without inertia) and repaired however far that is.
  const std::string xml = TinyUrdf(R"(
  <joint name="spin" type="continuous"><parent link="base"/><child link="rotor"/><axis xyz="0 0 1"/></joint>
  <link name="rotor"><inertial><mass value="1e-6"/><inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/></inertial></link>)");
  const RobotDescription d = ParseUrdfString(xml, "rotor.urdf");
  ASSERT_EQ(d.repairs.size(), 1u);
  EXPECT_EQ(d.repairs[0].kind, RepairKind::kInertia);
  EXPECT_GT(d.repairs[0].relative_change, 0.25);
  const BodyDescription& rotor = d.bodies[static_cast<std::size_t>(d.FindJoint("spin") + 1)];
  EXPECT_TRUE(Physical(rotor.inertia_com_B));
  EXPECT_DOUBLE_EQ(rotor.mass, 1e-6);
}

TEST(RobotDescriptionImport, InertiaPolicyNamesRoundTrip) {
  InertiaPolicy p = InertiaPolicy::kRepair;
  EXPECT_TRUE(ParseInertiaPolicy("strict", &p));
  EXPECT_EQ(p, InertiaPolicy::kStrict);
  EXPECT_STREQ(ToString(p), "strict");
  EXPECT_FALSE(ParseInertiaPolicy("lenient", &p));
  EXPECT_EQ(p, InertiaPolicy::kStrict);
}

}  // namespace
}  // namespace stance::model
