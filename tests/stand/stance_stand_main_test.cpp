// stance-stand: exit codes (0 stood, 1 did not, 2 bad input), the JSON summary
// on stdout, progress lines on stderr.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "run_program.hpp"

namespace {

const std::string kBinary = STANCE_STAND_BINARY;
const std::string kSource = STANCE_SOURCE_DIR;

using stance::testing::Outcome;

Outcome Execute(const std::string& args) { return stance::testing::Execute(kBinary, args); }

std::string WriteConfig(const std::string& name, const std::string& text) {
  return stance::testing::WriteTempFile(name, text);
}

TEST(StanceStand, HelpExitsZero) { EXPECT_EQ(Execute("--help").code, 0); }

TEST(StanceStand, StandingRunExitsZeroWithOneJsonLine) {
  const Outcome run = Execute("--duration 1");
  EXPECT_EQ(run.code, 0) << run.out;
  EXPECT_EQ(run.out.rfind("{\"", 0), 0u) << run.out;
  EXPECT_NE(run.out.find("\"verdict\":\"stood\""), std::string::npos);
}

TEST(StanceStand, FallExitsOne) {
  const std::string path = WriteConfig(
      "fall.json", R"({"model": ")" + kSource + R"(/deploy/robots/quadruped.urdf", "duration": 0.2,
          "criteria": {"fall_height": 0.0}})");
  const Outcome run = Execute("--config " + path);
  EXPECT_EQ(run.code, 1) << run.out;
  EXPECT_NE(run.out.find("\"verdict\":\"fell\""), std::string::npos) << run.out;
}

TEST(StanceStand, BadInputExitsTwo) {
  EXPECT_EQ(Execute("--config /nonexistent.json").code, 2);
  EXPECT_EQ(Execute("--no-such-flag").code, 2);
  EXPECT_EQ(
      Execute("--config " + WriteConfig("typo.json", R"({"model": "x.urdf", "durration": 1})"))
          .code,
      2);
  EXPECT_EQ(
      Execute("--config " + WriteConfig("nourdf.json", R"({"model": "/nonexistent.urdf"})")).code,
      2);
  const std::string urdf = WriteConfig(
      "bad.urdf",
      "<robot name='b'><link name='a'><inertial><mass value='-1'/></inertial></link></robot>");
  EXPECT_EQ(
      Execute("--config " + WriteConfig("badurdf.json", "{\"model\": \"" + urdf + "\"}")).code, 2);
  const std::string joint = WriteConfig(
      "badjoint.json",
      R"({"model": ")" + kSource +
          R"(/deploy/robots/quadruped.urdf", "standing": {"joint_angles": {"LF_KNEE": 1}}})");
  EXPECT_EQ(Execute("--config " + joint).code, 2);
}

}  // namespace
