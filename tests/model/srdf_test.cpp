// SRDF group states → standing postures: the test SRDF of tests/data/import,
// and malformed input that must name the file, the group state and the joint.
#include "stance/model/srdf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "robot_fixtures.hpp"

namespace stance::model {
namespace {

const std::string kSrdf = testing::SourcePath("tests/data/import/standing.srdf");

RobotDescription ImportRobot() {
  return ParseUrdfFile(testing::SourcePath("tests/data/import/placeholder_root.urdf"));
}

void ExpectError(const std::string& xml, const std::string& state,
                 std::initializer_list<std::string> needles) {
  try {
    StandingPoseFromSrdf(ParseSrdfString(xml, "bad.srdf"), state, ImportRobot());
    FAIL() << "no ModelError for:\n" << xml;
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.srdf"), std::string::npos) << what;
    for (const std::string& needle : needles) {
      EXPECT_NE(what.find(needle), std::string::npos) << "'" << needle << "' not in: " << what;
    }
  }
}

TEST(Srdf, GroupStatesAreReadInFileOrder) {
  const SrdfDescription srdf = ParseSrdfFile(kSrdf);
  EXPECT_EQ(srdf.robot, "import_quadruped");
  ASSERT_EQ(srdf.group_states.size(), 2u);
  EXPECT_EQ(srdf.group_states[0].name, "standing");
  EXPECT_EQ(srdf.group_states[0].group, "all_legs");
  ASSERT_EQ(srdf.group_states[0].joints.size(), 13u);  // root_joint + 12
  EXPECT_EQ(srdf.group_states[0].joints[0].first, "root_joint");
  EXPECT_EQ(srdf.group_states[0].joints[0].second.size(), 7u);
  EXPECT_NE(srdf.FindGroupState("crouch"), nullptr);
  EXPECT_EQ(srdf.FindGroupState("sitting"), nullptr);
}

TEST(Srdf, StandingPoseGivesTheAnglesAndTheRootJointsHeight) {
  const StandingPose pose = StandingPoseFromSrdf(ParseSrdfFile(kSrdf), "standing", ImportRobot());
  ASSERT_EQ(pose.joint_angles.size(), 12u);
  EXPECT_DOUBLE_EQ(pose.joint_angles.at("RH_HFE"), 0.7);
  EXPECT_DOUBLE_EQ(pose.joint_angles.at("RH_KFE"), -1.4);
  // root_joint "0 0 z 0 0 0 1": z is where the sphere feet touch (legs 0.2 + 0.2, r = 2 cm).
  ASSERT_TRUE(pose.base_height.has_value());
  EXPECT_NEAR(*pose.base_height, 0.4 * std::cos(0.7) + 0.02, 1e-6);
  EXPECT_TRUE(pose.warnings.empty());
  const StandingPose crouch = StandingPoseFromSrdf(ParseSrdfFile(kSrdf), "crouch", ImportRobot());
  EXPECT_EQ(crouch.joint_angles.size(), 8u);
  EXPECT_FALSE(crouch.base_height.has_value());
}

TEST(Srdf, MissingGroupStateListsTheFilesStates) {
  try {
    StandingPoseFromSrdf(ParseSrdfFile(kSrdf), "sitting", ImportRobot());
    FAIL();
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("standing.srdf"), std::string::npos) << what;
    EXPECT_NE(what.find("'sitting'"), std::string::npos) << what;
    EXPECT_NE(what.find("'standing', 'crouch'"), std::string::npos) << what;
  }
}

TEST(Srdf, UnknownJointNamesTheFileAndTheJoint) {
  ExpectError(R"(<robot name="r"><group_state name="standing" group="all">
      <joint name="LF_HFE" value="0.7"/><joint name="LF_KNEE" value="-1.4"/></group_state></robot>)",
              "standing", {"group_state 'standing'", "joint 'LF_KNEE'", "placeholder_root.urdf"});
}

TEST(Srdf, TiltedBaseOrientationIsIgnoredWithAWarning) {
  const SrdfDescription srdf = ParseSrdfString(R"(<robot name="r">
      <group_state name="standing" group="all"><joint name="root_joint" value="0 0 0.3 0 0.1 0 0.995"/>
      </group_state></robot>)",
                                               "tilt.srdf");
  const StandingPose pose = StandingPoseFromSrdf(srdf, "standing", ImportRobot());
  EXPECT_DOUBLE_EQ(*pose.base_height, 0.3);
  ASSERT_EQ(pose.warnings.size(), 1u);
  EXPECT_NE(pose.warnings[0].find("orientation"), std::string::npos) << pose.warnings[0];
}

TEST(SrdfErrors, MalformedInputNamesTheElement) {
  ExpectError("<robot name='r'><group_state name=", "standing", {"not valid XML"});
  ExpectError("<srdf/>", "standing", {"<robot>"});
  ExpectError(
      R"(<robot name="r"><group_state name="standing"><joint name="LF_HFE" value="fast"/></group_state></robot>)",
      "standing", {"joint 'LF_HFE'", "fast"});
  ExpectError(
      R"(<robot name="r"><group_state name="standing"><joint name="LF_HFE" value="1 2"/></group_state></robot>)",
      "standing", {"joint 'LF_HFE'", "got 2"});
  ExpectError(
      R"(<robot name="r"><group_state name="standing"><joint value="1"/></group_state></robot>)",
      "standing", {"group_state 'standing'", "name"});
  ExpectError(R"(<robot name="r"/>)", "standing", {"no group_state"});
  try {
    ParseSrdfFile("/nonexistent/robot.srdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.srdf"), std::string::npos);
  }
}

}  // namespace
}  // namespace stance::model
