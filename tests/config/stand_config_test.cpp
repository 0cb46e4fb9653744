// StandConfig: the JSON format of docs/stand-config.md; errors name the key.
#include "stance/config/stand_config.hpp"

#include "stance/model/robot_description.hpp"
#include "stance/config/robot_setup.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace stance::config {
namespace {

void ExpectError(const std::string& json, const std::string& needle) {
  try {
    ParseStandConfig(json, "c.json", "/robots");
    FAIL() << "no ConfigError for " << json;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("c.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// An error of the URDF a config names is reported against the config and
// the key that led there (deploy/fuzz-programs: it named only the URDF).
TEST(RobotSetup, AModelErrorOfTheConfigsUrdfNamesTheConfigAndItsKey) {
  const std::string dir = STANCE_SOURCE_DIR "/deploy/robots";
  const auto expect = [&](const std::string& json, const std::string& prefix,
                          const std::string& needle) {
    try {
      RobotSetup setup(ParseStandConfig(json, "my.json", dir));
      FAIL() << "no ModelError for " << json;
    } catch (const model::ModelError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  expect(R"({"model": "quadruped.urdf", "feet": {"links": ["LF_foot", "LH_foot", "RF_foot", "nope"]}})",
         "my.json: feet.links: ", "link 'nope': foot link not found");
  expect(R"({"model": "no_such.urdf"})", "my.json: model: ", "cannot open the file");
}

TEST(StandConfig, DefaultConfigIsOurQuadruped) {
  // Found in the data folder (core/data_files.hpp): from the build tree,
  // build/share/stance/robots, a link to the repository's deploy/robots.
  const std::string path = DefaultConfigPath();
  EXPECT_NE(path.find("share/stance/robots/quadruped.json"), std::string::npos) << path;
  const StandConfig c = LoadStandConfigFile(path);
  const auto real = [](const std::string& p) {
    char* r = ::realpath(p.c_str(), nullptr);
    const std::string s = r ? r : "(" + p + ": not found)";
    std::free(r);
    return s;
  };
  EXPECT_EQ(real(c.model_path), real(std::string(STANCE_SOURCE_DIR) + "/deploy/robots/quadruped.urdf"));
  EXPECT_EQ(c.joint_angles.size(), 12u);
  EXPECT_DOUBLE_EQ(c.joint_angles.at("LF_KFE"), -1.5);
  ASSERT_TRUE(c.base_height.has_value());
  EXPECT_DOUBLE_EQ(c.duration, 10.0);
  EXPECT_EQ(c.motion, MotionType::kStand);
  EXPECT_EQ(c.feet.links.size(), 4u);
  EXPECT_DOUBLE_EQ(c.simulator.h, c.h);
  EXPECT_DOUBLE_EQ(c.simulator.contact.mu, c.mu);
}

TEST(StandConfig, EveryKeyIsRead) {
  const StandConfig c = ParseStandConfig(R"({
    "model": "r.urdf",
    "feet": {"links": ["a", "b"], "radius": 0.03},
    "standing": {"joint_angles": {"j1": 0.5}, "base_height": 0.4},
    "ground": {"friction": 0.3},
    "duration": 2.5, "drop_height": 0.02,
    "motion": {"type": "sway", "amplitude": 0.01, "frequency": 1.5, "ramp": 0.5, "direction": [1, 0, 0]},
    "control": {"h": 0.002, "kp": 100, "kd": 20, "phase2": false,
                "contact_detection": {"activate_gap": 0.001, "release_gap": 0.004}},
    "simulator": {"substeps": 4, "modulus": 2e9, "damping": 1e4, "tangential_stiffness": 2e6,
                  "tangential_damping": 1e4, "joint_damping": 0.1, "joint_limit_stops": false},
    "criteria": {"height": 0.02, "tilt_deg": 2, "slip": 0.01, "settle": 0.5}
  })",
                                         "c.json", "/robots");
  EXPECT_EQ(c.model_path, "/robots/r.urdf");
  EXPECT_EQ(c.feet.links[1], "b");
  EXPECT_DOUBLE_EQ(c.feet.radius, 0.03);
  EXPECT_DOUBLE_EQ(*c.base_height, 0.4);
  EXPECT_DOUBLE_EQ(c.mu, 0.3);
  EXPECT_DOUBLE_EQ(c.simulator.contact.mu, 0.3);
  EXPECT_EQ(c.motion, MotionType::kSway);
  EXPECT_DOUBLE_EQ(c.sway.frequency, 1.5);
  EXPECT_TRUE(c.sway.direction.isApprox(Vector3::UnitX()));
  EXPECT_DOUBLE_EQ(c.h, 0.002);
  EXPECT_DOUBLE_EQ(c.simulator.h, 0.002);
  EXPECT_FALSE(c.phase2);
  EXPECT_DOUBLE_EQ(c.detection.release_gap, 0.004);
  EXPECT_EQ(c.simulator.substeps, 4);
  EXPECT_FALSE(c.simulator.joint_limit_stops);
  EXPECT_DOUBLE_EQ(c.criteria.settle, 0.5);
}

TEST(StandConfig, AbsoluteModelPathIsKept) {
  EXPECT_EQ(ParseStandConfig(R"({"model": "/abs/r.urdf"})", "c.json", "/robots").model_path,
            "/abs/r.urdf");
}

TEST(StandConfig, ErrorsNameTheKey) {
  ExpectError("{", "not valid JSON");
  // A number beyond double's range: named with its line, not an abort.
  ExpectError("{\"model\": \"r\",\n \"duration\": 1e999}",
              "line 2, column 14: number 1e999 is beyond the range of a double");
  ExpectError(R"({"duration": 1})", "model: missing");
  ExpectError(R"({"model": 3})", "model: expected a string");
  ExpectError(R"({"model": "r", "duraton": 1})", "duraton: unknown key");
  ExpectError(R"({"model": "r", "standing": {"joint_angles": {"j": "x"}}})",
              "standing.joint_angles.j: expected a number");
  ExpectError(R"({"model": "r", "ground": {"friction": -1}})", "ground.friction: must be in");
  ExpectError(R"({"model": "r", "motion": {"type": "gallop"}})", "motion.type");
  ExpectError(R"({"model": "r", "motion": {"type": "sway", "direction": [0, 1]}})",
              "motion.direction");
  ExpectError(R"({"model": "r", "control": {"contact_detection": {"gap": 1}}})",
              "control.contact_detection.gap: unknown key");
  ExpectError(R"({"model": "r", "control": {"phase1_objective": "fast"}})",
              "control.phase1_objective: expected \"tracking\" or \"paper\"");
  ExpectError(R"({"model": "r", "motion": {"type": "trot", "speed": 9}})", "motion.speed: must be in");
  ExpectError(R"({"model": "r", "motion": {"type": "crawl", "duty": 0.5}})", "motion.duty: must be in");
  ExpectError(R"({"model": "r", "motion": {"type": "trot", "gait": "pace"}})",
              "motion.gait: unknown key");
}

TEST(StandConfig, WalkKeysAreReadAndWalkingCriteriaDefaulted) {
  const StandConfig c = ParseStandConfig(
      R"({"model": "r.urdf", "motion": {"type": "trot", "speed": 0.25, "lateral_speed": 0.05,
          "yaw_rate": 0.1, "start": 2, "period": 0.5, "duty": 0.6, "step_height": 0.04},
          "control": {"phase1_objective": "paper"}})",
      "t.json", "/cfg");
  EXPECT_EQ(c.motion, MotionType::kTrot);
  EXPECT_EQ(c.walk.gait, Gait::kTrot);
  EXPECT_DOUBLE_EQ(c.walk.forward_speed, 0.25);
  EXPECT_DOUBLE_EQ(c.walk.lateral_speed, 0.05);
  EXPECT_DOUBLE_EQ(c.walk.yaw_rate, 0.1);
  EXPECT_DOUBLE_EQ(c.walk_start, 2.0);
  EXPECT_DOUBLE_EQ(c.gait.trot.period, 0.5);
  EXPECT_DOUBLE_EQ(c.gait.trot.duty, 0.6);
  EXPECT_DOUBLE_EQ(c.gait.step_height, 0.04);
  EXPECT_EQ(c.phase1_objective, contact::Phase1Objective::kPaper);
  EXPECT_DOUBLE_EQ(c.criteria.tilt_deg, 5.0);  // walking criteria
  EXPECT_DOUBLE_EQ(c.criteria.slip, 0.005);
  // A criteria object still wins, whatever its place in the file.
  const StandConfig d = ParseStandConfig(
      R"({"model": "r.urdf", "criteria": {"tilt_deg": 3}, "motion": {"type": "crawl"}})", "t.json",
      "/cfg");
  EXPECT_DOUBLE_EQ(d.criteria.tilt_deg, 3.0);
  EXPECT_DOUBLE_EQ(d.walk.forward_speed, 0.1);
}

TEST(StandConfig, ModelImportAndSrdfKeysAreRead) {
  const StandConfig c = ParseStandConfig(R"({
    "model": "r.urdf",
    "model_import": {"inertia_policy": "strict", "max_repair_change": 0.1},
    "standing": {"srdf": "r.srdf", "group_state": "crouch", "joint_angles": {"j1": 0.5}},
    "feet": {"links": ["shank"], "radius": 0.01, "centre": [0, 0, 0.22]}
  })",
                                         "c.json", "/robots");
  EXPECT_EQ(c.inertia_policy, model::InertiaPolicy::kStrict);
  EXPECT_DOUBLE_EQ(c.max_repair_change, 0.1);
  EXPECT_EQ(c.srdf_path, "/robots/r.srdf");  // relative to the config, like the model
  EXPECT_EQ(c.group_state, "crouch");
  EXPECT_DOUBLE_EQ(c.joint_angles.at("j1"), 0.5);
  ASSERT_TRUE(c.feet.centre.has_value());
  EXPECT_TRUE(c.feet.centre->isApprox(Vector3(0, 0, 0.22)));
  const StandConfig d = ParseStandConfig(R"({"model": "r.urdf"})", "c.json", "/robots");
  EXPECT_EQ(d.inertia_policy, model::InertiaPolicy::kRepair);
  EXPECT_TRUE(d.srdf_path.empty());
  EXPECT_EQ(d.group_state, "standing");
  EXPECT_FALSE(d.feet.centre.has_value());
  ExpectError(R"({"model": "r", "model_import": {"inertia_policy": "lenient"}})",
              "model_import.inertia_policy: expected \"repair\" or \"strict\"");
  ExpectError(R"({"model": "r", "model_import": {"policy": "strict"}})",
              "model_import.policy: unknown key");
  ExpectError(R"({"model": "r", "standing": {"srdf": 1}})", "standing.srdf: expected a string");
}

TEST(StandConfig, DefaultConfigOfAUrdfHasEveryDefault) {
  const StandConfig c = DefaultStandConfig("robots/dog.urdf");
  const StandConfig reference = ParseStandConfig(R"({"model": "robots/dog.urdf"})", "x", "");
  EXPECT_EQ(c.model_path, "robots/dog.urdf");
  EXPECT_NE(c.source.find("robots/dog.urdf"), std::string::npos);
  EXPECT_TRUE(c.joint_angles.empty());
  EXPECT_TRUE(c.feet.links.empty());
  EXPECT_FALSE(c.base_height.has_value());
  EXPECT_DOUBLE_EQ(c.duration, reference.duration);
  EXPECT_DOUBLE_EQ(c.simulator.h, c.h);
  EXPECT_DOUBLE_EQ(c.simulator.contact.mu, c.mu);
}

TEST(StandConfig, MissingFileIsAConfigError) {
  EXPECT_THROW(LoadStandConfigFile("/nonexistent/stand.json"), ConfigError);
}

}  // namespace
}  // namespace stance::config
