// stance-sim as a program: --help, exit codes for bad input (2) and for no
// controller (1, with the summary still written), the JSON line on stdout.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "run_program.hpp"

#include "fake_actuation.hpp"
#include "test_domain.hpp"

namespace {

::testing::Environment* const kShm =
    ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);

const std::string kBinary = STANCE_SIM_BINARY;

using stance::testing::Outcome;

Outcome Execute(const std::string& args) { return stance::testing::Execute(kBinary, args); }

// "--domain N" with N shifted by STANCE_TEST_DOMAIN_BASE.
std::string Domain(int n) { return "--domain " + std::to_string(stance::testing::TestDomain(n)) + " "; }

std::string Write(const std::string& name, const std::string& text) {
  return stance::testing::WriteTempFile(name, text);
}

TEST(StanceSim, HelpExitsZero) {
  const Outcome run = Execute("--help");
  EXPECT_EQ(run.code, 0);
  EXPECT_NE(run.out.find("--timing"), std::string::npos);
}

TEST(StanceSim, BadInputExitsTwo) {
  EXPECT_EQ(Execute("--no-such-flag").code, 2);
  EXPECT_EQ(Execute("--timing fast").code, 2);
  EXPECT_EQ(Execute("--motion walk").code, 2);
  EXPECT_EQ(Execute("--duration -1").code, 2);
  EXPECT_EQ(Execute("--max-missed 0").code, 2);
  EXPECT_EQ(Execute("--robot /nonexistent.json").code, 2);
  EXPECT_EQ(Execute("--robot " + Write("typo.json", R"({"model": "x.urdf", "durration": 1})")).code,
            2);
  EXPECT_EQ(Execute(Domain(80) + "--robot " +
                    Write("nourdf.json", R"({"model": "/nonexistent.urdf"})"))
                .code,
            2);
}

TEST(StanceSim, BadQosFileExitsThree) {
  EXPECT_EQ(Execute(Domain(81) + "--qos /nonexistent.xml --start-timeout 0.2").code, 3);
}

TEST(StanceSim, NoControllerExitsOneAndStillWritesTheSummary) {
  const std::string summary = ::testing::TempDir() + "no_controller_summary.json";
  std::remove(summary.c_str());
  const Outcome run = Execute(Domain(82) + "--start-timeout 0.3 --duration 0.1 --summary " + summary);
  EXPECT_EQ(run.code, 1) << run.out;
  EXPECT_EQ(run.out.rfind("{\"", 0), 0u) << run.out;
  EXPECT_NE(run.out.find("\"verdict\":\"no_controller\""), std::string::npos) << run.out;
  std::ifstream in(summary);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("controller not found: no command for tick 0 within 0.3 s"),
            std::string::npos)
      << text.str();
}

}  // namespace
