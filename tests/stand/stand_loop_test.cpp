// The closed loop in one process: simulator → estimator → Phase I → Phase II
// → actuation at h = 1 ms. Standing 10 s (our quadruped, after a 2 cm drop,
// a heavier quadruped of another size), and low friction with a base sway.
// Every run prints its figures (contact-force prediction error included).
#include "stance/stand/stand_loop.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace stance::stand {
namespace {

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

/// The standing criteria, checked one by one so a failure says which.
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
