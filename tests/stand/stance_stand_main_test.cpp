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

// --- Zero-config start (issue 15) ---

std::string Import(const std::string& name) { return kSource + "/tests/data/import/" + name; }

TEST(StanceStand, UrdfAloneStandsAndReportsTheRepairs) {
  const Outcome run = Execute("--urdf " + Import("triangle_miss.urdf") + " --duration 1");
  EXPECT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("\"verdict\":\"stood\""), std::string::npos) << run.out;
  // One entry per thigh, each with link, what and relative change.
  EXPECT_NE(run.out.find("\"model_repairs\":[{"), std::string::npos) << run.out;
  for (const char* leg : {"LF", "RF", "LH", "RH"}) {
    EXPECT_NE(run.out.find("\"link\":\"" + std::string(leg) + "_thigh\""), std::string::npos)
        << run.out;
  }
  EXPECT_NE(run.out.find("\"relative_change\":0.0190"), std::string::npos) << run.out;
}

TEST(StanceStand, RepairsArePrintedOneLinePerRepairBeforeTheRun) {
  // stderr to a file; the trailing '#' comments out Execute's own 2>/dev/null.
  const std::string err = ::testing::TempDir() + "stand_err.txt";
  const Outcome run = stance::testing::Execute(kBinary, "--urdf " + Import("sensor_frames.urdf") +
                                                            " --srdf " + Import("standing.srdf") +
                                                            " --duration 1 2>" + err + " #");
  EXPECT_EQ(run.code, 0) << run.out;
  std::ifstream file(err);
  std::string line, first_progress;
  int repairs = 0;
  bool repair_after_progress = false;
  while (std::getline(file, line)) {
    if (line.rfind("stance-stand: model repair: link '", 0) == 0) {
      ++repairs;
      repair_after_progress = repair_after_progress || !first_progress.empty();
    }
    if (line.rfind("t ", 0) == 0 && first_progress.empty()) first_progress = line;
  }
  EXPECT_EQ(repairs, 2);  // camera_link, lidar_link
  EXPECT_FALSE(first_progress.empty());
  EXPECT_FALSE(repair_after_progress);
}

TEST(StanceStand, ZeroConfigErrorsSayWhatToAdd) {
  // Mesh feet: exit 2; with --foot-radius it stands.
  EXPECT_EQ(Execute("--urdf " + Import("mesh_feet.urdf") + " --duration 0.5").code, 2);
  EXPECT_EQ(Execute("--urdf " + Import("mesh_feet.urdf") + " --foot-radius 0.02 --srdf " +
                    Import("standing.srdf") + " --duration 0.5")
                .code,
            0);
  // Beyond the repair bound, strict policy, a missing group state: exit 2.
  EXPECT_EQ(Execute("--urdf " + Import("beyond_bound.urdf")).code, 2);
  EXPECT_EQ(Execute("--urdf " + Import("triangle_miss.urdf") + " --inertia-policy strict").code, 2);
  // --urdf replaces a config's model.
  EXPECT_EQ(Execute("--urdf " + Import("triangle_miss.urdf") + " --duration 0.5 --config " +
                    WriteConfig("other.json", "{\"model\": \"/nonexistent.urdf\"}"))
                .code,
            0);
  EXPECT_EQ(Execute("--urdf " + Import("triangle_miss.urdf") + " --srdf " +
                    Import("standing.srdf") + " --group-state sitting")
                .code,
            2);
  EXPECT_EQ(Execute("--urdf " + Import("triangle_miss.urdf") + " --inertia-policy lenient").code,
            2);
}

TEST(StanceStand, ConfigKeyChoosesTheInertiaPolicy) {
  const std::string strict =
      WriteConfig("strict.json", "{\"model\": \"" + Import("non_pd_link.urdf") +
                                     "\", \"model_import\": {\"inertia_policy\": \"strict\"}}");
  EXPECT_EQ(Execute("--config " + strict + " --duration 0.5").code, 2);
  EXPECT_EQ(Execute("--config " + strict + " --inertia-policy repair --duration 0.5").code, 0);
}

}  // namespace
