// The closed loop in one process: simulator → estimator → Phase I → Phase II
// → actuation at h = 1 ms. Standing 10 s (our quadruped, after a 2 cm drop,
// a heavier quadruped of another size), and low friction with a base sway.
// Every run prints its figures (contact-force prediction error included).
#include "stance/stand/stand_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace stance::stand {
namespace {

// The robot config's vocabulary (components/config) and the monitor's (simulator/).
using config::ConfigError;
using config::DefaultConfigPath;
using config::DefaultStandConfig;
using config::LoadStandConfigFile;
using config::MotionType;
using config::SetMotionType;
using config::StandConfig;
using sim::Verdict;

const std::string kSource = STANCE_SOURCE_DIR;

void Print(const char* name, const StandReport& r) {
  std::printf(
      "[ %s ] %s%s%s | height err %.2e m, tilt %.2e deg, foot slip %.2e m (slide %.2e m), "
      "torque %.1f%% of limit (peak %.1f%%, %ld saturated ticks)\n"
      "    contact force prediction error: per foot RMS %.3e N (%.2e of weight), max %.3e N, "
      "total RMS %.3e N; Phase I failures %ld, Phase II fallbacks %ld, safe ticks %ld\n"
      "    slipping feet %ld, of which predicted on the cone %ld; base path error %.2e m of "
      "%.2e m asked; %.1fx real time (simulator alone %.1fx)\n",
      name, ToString(r.verdict), r.reason.empty() ? "" : ": ", r.reason.c_str(), r.max_height_error,
      r.max_tilt_deg, r.max_foot_slip, r.max_foot_slide, 100 * r.max_torque_fraction,
      100 * r.peak_torque_fraction, r.saturated_ticks, r.force_rms_error,
      r.force_rms_error / r.weight, r.force_max_error, r.total_force_rms_error, r.phase1_failures,
      r.phase2_fallbacks, r.safe_ticks, r.slip_samples, r.slip_on_cone, r.max_base_offset,
      r.max_reference_offset, r.real_time_factor(), r.sim_real_time_factor());
}

/// The issue's standing criteria, checked one by one so a failure says which.
void ExpectStood(const StandReport& r, double duration) {
  EXPECT_EQ(r.verdict, Verdict::kStood) << r.reason;
  EXPECT_NEAR(r.simulated, duration, 1e-9);
  EXPECT_LE(r.max_height_error, 0.01);
  EXPECT_LE(r.max_tilt_deg, 1.0);
  EXPECT_LE(r.max_foot_slip, 0.001);
  EXPECT_LE(r.max_torque_fraction, 1.0);
  EXPECT_EQ(r.phase1_failures, 0);
  EXPECT_EQ(r.safe_ticks, 0);
}

TEST(StandLoop, OwnQuadrupedStandsTenSeconds) {
  const StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  ASSERT_DOUBLE_EQ(config.duration, 10.0);
  StandLoop loop(config);
  const StandReport r = loop.Run();
  Print("own quadruped, 10 s", r);
  ExpectStood(r, 10.0);
  EXPECT_EQ(r.saturated_ticks, 0);
  // Standing still, the torque-controlled legs make the ground carry the
  // forces Phase II chose: the prediction is within 1% of the weight.
  EXPECT_LT(r.force_rms_error, 0.01 * r.weight);
}

TEST(StandLoop, OwnQuadrupedStandsAfterATwoCentimetreDrop) {
  StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  config.drop_height = 0.02;
  StandLoop loop(config);
  const StandReport r = loop.Run();
  Print("own quadruped, 2 cm drop, 10 s", r);
  ExpectStood(r, 10.0);
  // The window starts after touchdown (≈ 64 ms) plus the settle time.
  EXPECT_GT(r.window_start, 0.06 + config.criteria.settle);
  // The landing itself: a rigid-contact QP asks to stop the robot within one
  // tick, so the first ticks after touchdown are clamped (reported, not hidden).
  EXPECT_GE(r.peak_torque_fraction, r.max_torque_fraction);
}

TEST(StandLoop, HeavierQuadrupedOfAnotherSizeStandsTenSeconds) {
  const StandConfig config = LoadStandConfigFile(kSource + "/tests/data/quadruped_large.json");
  StandLoop loop(config);
  EXPECT_NEAR(loop.model().total_mass(), 29.2, 1e-9);
  const StandReport r = loop.Run();
  Print("large quadruped (29.2 kg), 10 s", r);
  ExpectStood(r, 10.0);
}

TEST(StandLoop, ForeignStyleQuadrupedStandsFiveSeconds) {
  StandConfig config = LoadStandConfigFile(kSource + "/tests/data/foreign_quadruped.json");
  config.duration = 5.0;
  StandLoop loop(config);
  const StandReport r = loop.Run();
  Print("foreign-style quadruped, 5 s", r);
  ExpectStood(r, 5.0);
}

StandConfig LowFrictionSway(bool phase2) {
  StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  config.mu = 0.2;
  config.simulator.contact.mu = 0.2;
  config.duration = 5.0;
  config.motion = MotionType::kSway;
  config.sway.amplitude = 0.04;
  config.sway.frequency = 2.0;  // 6.3 m/s² peak: far above μ g
  config.sway.ramp = 1.0;
  config.phase2 = phase2;
  config.criteria.slip = 1.0;  // slipping is the point here
  config.max_horizontal_acceleration = 100.0;  // ask beyond the cone (default: 0.7 μ g)
  config.criteria.tilt_deg = 5.0;
  config.criteria.height = 0.02;
  return config;
}

TEST(StandLoop, LowFrictionSwaySlipsOnThePredictedFrictionCone) {
  // Phase I's torques: the feet the simulator shows slipping are those the
  // controller predicted on the boundary of the friction cone. Measured:
  // 99.7 % of 4721 slipping foot-ticks with the factored Phase I (its
  // vertex solutions put a sliding foot's friction on a pyramid edge),
  // 92.5 % of 5325 with the dense form.
  StandLoop loop(LowFrictionSway(false));
  const StandReport r = loop.Run();
  Print("mu = 0.2, sway 4 cm at 2 Hz, Phase I torques", r);
  EXPECT_NE(r.verdict, Verdict::kFell) << r.reason;
  EXPECT_NE(r.verdict, Verdict::kDiverged) << r.reason;
  ASSERT_GT(r.slip_samples, 100);
  const double on_cone = static_cast<double>(r.slip_on_cone) / r.slip_samples;
  std::printf("    slipping feet predicted on the cone: %.1f%%\n", 100 * on_cone);
  EXPECT_GE(on_cone, 0.95);
}

TEST(StandLoop, LowFrictionSwayBeyondTheConeIsSlowedNotSlid) {
  // The same sway with the default cap on the base task's horizontal
  // acceleration (0.7 μ g): the motion layer asks for what friction can
  // give, so the base falls behind its path instead of the feet sliding.
  StandConfig capped = LowFrictionSway(true);
  capped.max_horizontal_acceleration.reset();
  const StandReport slowed = StandLoop(capped).Run();
  Print("mu = 0.2, sway 4 cm at 2 Hz, capped at 0.7 mu g", slowed);
  const StandReport slid = StandLoop(LowFrictionSway(true)).Run();
  EXPECT_NE(slowed.verdict, Verdict::kFell) << slowed.reason;
  EXPECT_LT(slowed.max_foot_slide, 0.5 * slid.max_foot_slide);
  EXPECT_LT(slowed.slip_samples, slid.slip_samples / 10);
  EXPECT_LT(slowed.max_height_error, slid.max_height_error);
}

TEST(StandLoop, LowFrictionSwayWithPhaseTwoIsReported) {
  // With Phase II the smoothed impulses of feet Phase I predicts sliding may
  // lie inside the cone; the simulator then keeps them stuck. Report what
  // happens; require only that the robot stays up and that any slipping foot
  // was predicted on the cone.
  StandLoop loop(LowFrictionSway(true));
  const StandReport r = loop.Run();
  Print("mu = 0.2, sway 4 cm at 2 Hz, Phase II torques", r);
  EXPECT_NE(r.verdict, Verdict::kFell) << r.reason;
  EXPECT_NE(r.verdict, Verdict::kDiverged) << r.reason;
  if (r.slip_samples > 0) {
    std::printf("    slipping feet predicted on the cone: %.1f%%\n",
                100.0 * static_cast<double>(r.slip_on_cone) / r.slip_samples);
  }
}

/// Our quadruped walking: `type` crawl or trot at `speed` for `duration` s.
StandConfig Walking(MotionType type, double speed, double duration) {
  StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  SetMotionType(type, config);
  config.walk.forward_speed = speed;
  config.duration = duration;
  return config;
}

void PrintWalk(const char* name, const StandReport& r) {
  Print(name, r);
  std::printf("    walk: %.4f m/s of %.4f asked (lateral %.4f), heading drift %.3f deg, %ld swings "
              "(%ld early, %ld late touchdowns), %ld stances in the window\n",
              r.achieved_speed, r.commanded_speed, r.achieved_lateral_speed,
              r.max_heading_drift_deg, r.swings, r.early_touchdowns, r.late_touchdowns, r.stances);
}

/// Walked: the verdict (walking criteria), speed within ±10 %, heading within
/// 5°, no solver failure, torques within the limits.
void ExpectWalked(const StandReport& r, double speed) {
  EXPECT_EQ(r.verdict, Verdict::kStood) << r.reason;
  ASSERT_TRUE(r.walking);
  EXPECT_NEAR(r.achieved_speed, speed, 0.1 * speed);
  EXPECT_LE(r.max_heading_drift_deg, 5.0);
  EXPECT_LE(r.max_foot_slip, 0.005) << "per stance";
  EXPECT_LE(r.max_torque_fraction, 1.0);
  EXPECT_EQ(r.phase1_failures, 0);
  EXPECT_EQ(r.safe_ticks, 0);
  EXPECT_GT(r.stances, 8);
}

TEST(StandLoop, OwnQuadrupedTrotsAtTheCommandedSpeed) {
  StandLoop loop(Walking(MotionType::kTrot, 0.3, 6.0));
  const StandReport r = loop.Run();
  PrintWalk("own quadruped, trot 0.3 m/s, 6 s", r);
  ExpectWalked(r, 0.3);
  EXPECT_GT(r.swings, 40);  // 5 s at T = 0.4 s, four legs
}

TEST(StandLoop, OwnQuadrupedCrawlsOneLegAtATime) {
  StandLoop loop(Walking(MotionType::kCrawl, 0.1, 13.0));
  const StandReport r = loop.Run();
  PrintWalk("own quadruped, crawl 0.1 m/s, 13 s", r);
  ExpectWalked(r, 0.1);
}

TEST(StandLoop, HeavierQuadrupedTrotsWithOnlyItsConfigChanged) {
  StandConfig config = LoadStandConfigFile(kSource + "/tests/data/quadruped_large.json");
  SetMotionType(MotionType::kTrot, config);
  config.duration = 6.0;
  StandLoop loop(config);
  const StandReport r = loop.Run();
  PrintWalk("large quadruped, trot 0.3 m/s, 6 s", r);
  ExpectWalked(r, 0.3);
}

TEST(StandLoop, TrotOnLowFrictionStaysUpAndSlipsOnThePredictedCone) {
  // μ = 0.3: the base task asks for at most 0.7 μ g horizontally, so the
  // robot walks (or slows); any foot the simulator shows slipping should be
  // one the controller predicted on the friction cone.
  StandConfig config = Walking(MotionType::kTrot, 0.3, 6.0);
  config.mu = 0.3;
  config.simulator.contact.mu = 0.3;
  config.criteria.speed_tolerance = 1.0;  // slowing down is allowed
  StandLoop loop(config);
  const StandReport r = loop.Run();
  PrintWalk("own quadruped, trot 0.3 m/s on mu = 0.3, 6 s", r);
  EXPECT_NE(r.verdict, Verdict::kFell) << r.reason;
  EXPECT_NE(r.verdict, Verdict::kDiverged) << r.reason;
  EXPECT_EQ(r.phase1_failures, 0);
  EXPECT_GT(r.achieved_speed, 0.0);
  if (r.slip_samples > 0) {
    EXPECT_GE(static_cast<double>(r.slip_on_cone) / r.slip_samples, 0.9);
  }
}

TEST(StandLoop, TrackingObjectiveRealizesTheSwayThePapersBrakes) {
  // The 2 cm, 0.5 Hz sway of docs/stand-config.md: Phase I's tracking form
  // realizes it (target: base path error ≤ 20 % of the amplitude); the
  // paper's objective predicts the feet sliding under a still base.
  StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  SetMotionType(MotionType::kSway, config);
  config.duration = 5.0;
  StandLoop tracking(config);
  const StandReport a = tracking.Run();
  Print("sway 2 cm, tracking objective, 5 s", a);
  config.phase1_objective = contact::Phase1Objective::kPaper;
  StandLoop paper(config);
  const StandReport b = paper.Run();
  Print("sway 2 cm, paper's objective, 5 s", b);
  EXPECT_EQ(a.verdict, Verdict::kStood) << a.reason;
  EXPECT_LE(a.max_base_offset, 0.2 * a.max_reference_offset);
  EXPECT_GE(b.max_base_offset, 0.9 * b.max_reference_offset);
}

TEST(StandLoop, BadJointNameInTheConfigIsAConfigError) {
  StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  config.joint_angles["LF_KNEE"] = -1.0;
  try {
    StandLoop loop(config);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("LF_KNEE"), std::string::npos) << e.what();
  }
}

// --- Robots as published (issue 15): tests/data/import ---

std::string ImportFile(const std::string& name) { return kSource + "/tests/data/import/" + name; }

/// What `stance-stand --urdf FILE --srdf standing.srdf` runs.
StandConfig ImportConfig(const std::string& robot, double duration) {
  StandConfig config = DefaultStandConfig(ImportFile(robot + ".urdf"));
  config.srdf_path = ImportFile("standing.srdf");
  config.duration = duration;
  return config;
}

TEST(StandLoop, RobotsWithPublishedDefectsStandOnTheirSrdfPosture) {
  for (const char* robot : {"placeholder_root", "sensor_frames", "non_pd_link", "triangle_miss",
                            "continuous_knees", "mesh_feet"}) {
    SCOPED_TRACE(robot);
    StandConfig config = ImportConfig(robot, 5.0);
    if (std::string(robot) == "mesh_feet") config.feet.radius = 0.02;
    StandLoop loop(config);
    // The SRDF's posture (HFE 0.7, KFE -1.4) and its base height (feet touching).
    const model::Model& m = loop.model();
    EXPECT_DOUBLE_EQ(loop.nominal_state().q[m.JointIndex("LH_HFE")], 0.7);
    EXPECT_DOUBLE_EQ(loop.nominal_state().q[m.JointIndex("LH_KFE")], -1.4);
    EXPECT_NEAR(loop.nominal_height(), 0.4 * std::cos(0.7) + 0.02, 1e-6);
    EXPECT_TRUE(loop.warnings().empty());
    const StandReport r = loop.Run();
    Print(robot, r);
    ExpectStood(r, 5.0);
    EXPECT_EQ(r.model_repairs.size(), m.description().repairs.size());
    EXPECT_NE(ToJson(r).find("\"model_repairs\":["), std::string::npos);
  }
}

TEST(StandLoop, ZeroConfigRobotStandsInItsZeroPoseKeptInsideTheLimits) {
  // No posture at all: the knees' limits [-2.7, -0.3] exclude 0, so they
  // stand 10 % of the range inside -0.3; the feet just touch.
  StandConfig config = DefaultStandConfig(ImportFile("placeholder_root.urdf"));
  config.duration = 3.0;
  StandLoop loop(config);
  const model::Model& m = loop.model();
  EXPECT_NEAR(loop.nominal_state().q[m.JointIndex("RF_KFE")], -0.3 - 0.24, 1e-12);
  EXPECT_DOUBLE_EQ(loop.nominal_state().q[m.JointIndex("RF_HFE")], 0.0);
  const StandReport r = loop.Run();
  Print("placeholder_root, zero config, 3 s", r);
  ExpectStood(r, 3.0);
  ASSERT_EQ(r.model_repairs.size(), 1u);
  EXPECT_EQ(r.model_repairs[0].link, "base");
}

TEST(StandLoop, ConfigAnglesOverrideTheSrdfAndAFarSrdfHeightIsNotUsed) {
  StandConfig config = ImportConfig("triangle_miss", 0.0);
  config.joint_angles["LF_KFE"] = -1.2;
  StandLoop loop(config);
  EXPECT_DOUBLE_EQ(loop.nominal_state().q[loop.model().JointIndex("LF_KFE")], -1.2);
  EXPECT_DOUBLE_EQ(loop.nominal_state().q[loop.model().JointIndex("RF_KFE")], -1.4);
  // An SRDF height 2 cm below touching (another tool's feet): stand at touching, warned.
  const std::string srdf = ::testing::TempDir() + "high.srdf";
  std::ofstream(srdf) << R"(<robot name="r"><group_state name="standing" group="all">
      <joint name="root_joint" value="0 0 0.37 0 0 0 1"/><joint name="LF_HFE" value="0.7"/>
      <joint name="LF_KFE" value="-1.4"/></group_state></robot>)";
  StandConfig high = ImportConfig("triangle_miss", 0.0);
  high.srdf_path = srdf;
  StandLoop far(high);
  ASSERT_EQ(far.warnings().size(), 1u);
  EXPECT_NE(far.warnings()[0].find("high.srdf"), std::string::npos) << far.warnings()[0];
  // The lowest foot (the unlisted legs stand at 0, knees -0.54) touches.
  const std::vector<Vector3> feet = far.model().FootCentres(far.nominal_state());
  double lowest = 1e9;
  for (const Vector3& p : feet) lowest = std::min(lowest, p.z() - 0.02);
  EXPECT_NEAR(lowest, 0.0, 1e-12);
  // An explicit base height wins over the SRDF's.
  high.base_height = 0.5;
  EXPECT_DOUBLE_EQ(StandLoop(high).nominal_height(), 0.5);
}

TEST(StandLoop, UnknownSrdfJointIsAModelErrorNamingTheSrdf) {
  const std::string srdf = ::testing::TempDir() + "unknown.srdf";
  std::ofstream(srdf) << R"(<robot name="r"><group_state name="standing" group="all">
      <joint name="LF_KNEE" value="-1.4"/></group_state></robot>)";
  StandConfig config = ImportConfig("placeholder_root", 0.0);
  config.srdf_path = srdf;
  try {
    StandLoop loop(config);
    FAIL();
  } catch (const model::ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown.srdf"), std::string::npos) << what;
    EXPECT_NE(what.find("joint 'LF_KNEE'"), std::string::npos) << what;
  }
}

TEST(StandLoop, ReportIsOneLineOfJson) {
  StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  config.duration = 0.5;
  StandLoop loop(config);
  int progress = 0;
  const StandReport r = loop.Run([&](const Progress&) { ++progress; });
  const std::string json = ToJson(r);
  EXPECT_EQ(json.find('\n'), std::string::npos);
  EXPECT_NE(json.find("\"verdict\":\"stood\""), std::string::npos) << json;
  EXPECT_EQ(progress, 0);  // one line per simulated second: none in 0.5 s
}

}  // namespace
}  // namespace stance::stand

namespace stance::stand {
namespace {

using config::DefaultConfigPath;
using config::LoadStandConfigFile;
using config::StandConfig;

TEST(StandLoop, PhaseSolversReplaceThePhasesAndTicksReportTheAppliedTorques) {
  // The hooks stance-paper uses: called once per tick, and with the library's
  // own solvers inside them the run is the default run, torque for torque.
  StandConfig config = LoadStandConfigFile(DefaultConfigPath());
  config.duration = 0.1;
  const auto record = [](std::vector<VectorX>& out) {
    return [&out](const TickRecord& r) {
      ASSERT_NE(r.tau, nullptr);
      EXPECT_TRUE(r.phase1_solved);
      EXPECT_TRUE(r.phase2_solved);
      EXPECT_GT(r.phase1_seconds, 0.0);
      out.push_back(*r.tau);
    };
  };
  std::vector<VectorX> plain, hooked;
  StandLoop(config).Run({}, record(plain));
  long phase1_calls = 0, phase2_calls = 0;
  PhaseSolvers solvers;
  solvers.phase1 = [&](const contact::ContactProblem& p, const contact::Phase1Parameters& params,
                       contact::Phase1Workspace& ws, contact::Phase1Result& r) {
    ++phase1_calls;
    contact::Phase1Solver::Solve(p, params, ws, r);
  };
  solvers.phase2 = [&](const contact::ContactProblem& p, const contact::Phase1Result& r1,
                       const contact::Phase2Parameters& params, contact::Phase2Workspace& ws,
                       contact::Phase2Result& r) {
    ++phase2_calls;
    contact::Phase2Solver::Solve(p, r1, params, ws, r);
  };
  const StandReport report = StandLoop(config).Run({}, record(hooked), solvers);
  EXPECT_EQ(report.ticks, 100);
  EXPECT_EQ(phase1_calls, 100);
  EXPECT_EQ(phase2_calls, 100);
  ASSERT_EQ(hooked.size(), plain.size());
  for (std::size_t k = 0; k < plain.size(); ++k) EXPECT_EQ(hooked[k], plain[k]) << "tick " << k;

  // A Phase I that fails holds the previous torques, and the tick says so.
  solvers.phase1 = [](const contact::ContactProblem& p, const contact::Phase1Parameters& params,
                      contact::Phase1Workspace& ws, contact::Phase1Result& r) {
    contact::Phase1Solver::Solve(p, params, ws, r);
    if (p.h > 0) r.status = contact::PhaseStatus::kSolverFailure;
  };
  long unsolved = 0, records = 0;
  const StandReport failing = StandLoop(config).Run(
      {},
      [&](const TickRecord& r) {
        ++records;
        unsolved += r.phase1_solved ? 0 : 1;
      },
      solvers);
  EXPECT_GT(records, 0);
  EXPECT_EQ(unsolved, records);  // (a fall ends the run before its tick's record)
  EXPECT_EQ(failing.phase1_failures, failing.ticks);
  EXPECT_EQ(failing.safe_ticks, failing.ticks);
}

}  // namespace
}  // namespace stance::stand
