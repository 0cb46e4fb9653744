// SimNode on a real bus (its own DDS domain per test, shared memory) against
// a test-side fake actuation: lockstep answers, missed / stale / rejected
// commands, the controller lost, no controller, realtime late commands,
// interruption, the telemetry CSV and the summary JSON.
#include "stance/sim/sim_node.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "fake_actuation.hpp"
#include "test_domain.hpp"
#include "stance/core/allocation_counter.hpp"
#include "stance/config/robot_setup.hpp"
#include "stance/config/stand_config.hpp"
#include "stance/sim/simulator.hpp"

namespace stance::sim {
namespace {

::testing::Environment* const kShm =
    ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);

using stance::testing::Answer;
using stance::testing::FakeActuation;
using stance::testing::Torques;

config::StandConfig Config(double duration) {
  config::StandConfig c = config::LoadStandConfigFile(config::DefaultConfigPath());
  c.duration = duration;
  return c;
}

bus::BusOptions BusOn(int domain) {
  bus::BusOptions o;
  o.domain = stance::testing::TestDomain(domain);  // STANCE_TEST_DOMAIN_BASE shifts it
  o.name = "stance/test-sim";
  return o;
}

SimNodeOptions Options(Timing timing = Timing::kLockstep) {
  SimNodeOptions o;
  o.timing = timing;
  o.start_timeout = 10.0;
  o.progress = false;
  return o;
}

bool AllZero(const TelemetryRow& r, Index nq) {
  for (Index j = 0; j < nq; ++j) {
    if (r.tau[static_cast<std::size_t>(j)] != 0.0) return false;
  }
  return true;
}

/// One run: the sim on `domain`, the fake actuation beside it.
struct Rig {
  Rig(int domain, double duration, const SimNodeOptions& options, Torques torques,
      stance::testing::Policy policy = {})
      : config(Config(duration)),
        setup(config),
        sim_bus(BusOn(domain)),
        node(config, sim_bus, options),
        fake(stance::testing::TestDomain(domain), setup, torques, std::move(policy)) {}

  SimSummary Go(const std::function<bool()>& stop = {}) {
    const auto t0 = std::chrono::steady_clock::now();
    SimSummary s = node.Run(stop);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
  }
  const TelemetryRow& row(long k) const { return node.telemetry()[static_cast<std::size_t>(k)]; }
  Index nq() const { return setup.model.nq(); }

  config::StandConfig config;
  config::RobotSetup setup;
  bus::Bus sim_bus;
  SimNode node;
  FakeActuation fake;
  double wall = 0.0;
};

TEST(SimNodeLockstep, AnswersEveryTickWithTheInProcessController) {
  Rig run(61, 1.0, Options(), Torques::kController);
  const SimSummary s = run.Go();
  EXPECT_EQ(s.verdict, RunVerdict::kStood) << s.reason;
  EXPECT_EQ(ExitCode(s.verdict), 0);
  EXPECT_EQ(s.ticks, 1000);
  EXPECT_NEAR(s.simulated_s, 1.0, 1e-9);
  EXPECT_EQ(s.missed_ticks, 0);
  EXPECT_EQ(s.stale_commands, 0);
  EXPECT_EQ(s.rejected_commands, 0);
  EXPECT_EQ(s.late_commands, 0);
  EXPECT_EQ(s.normal, 1000);
  EXPECT_EQ(s.latency[kStateToCommand].count, 999u);  // tick 0 is startup
  EXPECT_EQ(s.latency[kHopCommand].count, 999u);
  EXPECT_GT(s.latency[kStateToCommand].median, 0.0);
  EXPECT_GT(s.max_dtau_dt, 0.0);
  EXPECT_FALSE(s.max_dtau_joint_name.empty());
  for (long k = 0; k < s.ticks; ++k) {
    ASSERT_EQ(run.row(k).use, CommandUse::kOnTime) << k;
    ASSERT_EQ(run.row(k).tick, static_cast<std::uint64_t>(k));
  }
  std::printf("lockstep, in-process controller behind DDS: %.0f ticks/s (wall %.3f s), "
              "state-to-command median %.1f us p99 %.1f us, step median %.1f us\n",
              static_cast<double>(s.ticks) / s.wall_s, s.wall_s,
              s.latency[kStateToCommand].median, s.latency[kStateToCommand].p99,
              s.step_median_us);
  ::testing::Test::RecordProperty("ticks_per_second",
                                  std::to_string(static_cast<double>(s.ticks) / s.wall_s));
}

TEST(SimSummary, KeepsTheFirstAndTheLatestInstanceSwitches) {
  // A storm of flaps (1000 switches) must not push the takeover that ends it
  // out of the summary: the first and the latest half are kept, in order.
  SimSummary s;
  constexpr int kHalf = kMaxInstanceSwitches / 2;
  for (int i = 0; i < 1000; ++i) {
    s.Switch(s.switch_count).tick = i;
    ++s.switch_count;
  }
  int kept = 0;
  for (int i = 0; i < s.switch_count; ++i) {
    const bool expected = i < kHalf || i >= 1000 - kHalf;
    EXPECT_EQ(s.IsSwitchKept(i), expected) << i;
    if (s.IsSwitchKept(i)) {
      EXPECT_EQ(s.Switch(i).tick, i);
      ++kept;
    }
  }
  EXPECT_EQ(kept, kMaxInstanceSwitches);
  EXPECT_FALSE(s.IsSwitchKept(1000));
  SimSummary few;  // below the cap every switch is kept
  for (int i = 0; i < 10; ++i) few.Switch(few.switch_count++).tick = i;
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(few.IsSwitchKept(i) && few.Switch(i).tick == i);
}

TEST(SimSummary, AnInstanceThatComesBackWithinTheWindowIsACoverNotASwitch) {
  // Phase II's standby 5 answers ticks 100-101 for its late primary 10,
  // which keeps its input (bus::OwnerRule's cover); then a kill of the
  // estimator's primary moves the estimator to 5 for good. A stage whose
  // instance comes back only after 200 ms switched twice.
  SimSummary s;
  const auto add = [&s](bus::Stage stage, std::uint32_t from, std::uint32_t to, long tick,
                        double at_ms) {
    InstanceSwitch& x = s.Switch(s.switch_count++);
    x.stage = static_cast<int>(stage);
    x.from = from;
    x.to = to;
    x.tick = tick;
    x.arrival_ns = static_cast<std::int64_t>(at_ms * 1e6);
  };
  add(bus::Stage::kPhase2, 10, 5, 100, 100.0);
  add(bus::Stage::kEstimator, 10, 5, 101, 101.0);  // another stage's switch between
  add(bus::Stage::kPhase2, 5, 10, 102, 104.0);
  add(bus::Stage::kActuation, 10, 5, 500, 500.0);
  add(bus::Stage::kActuation, 5, 10, 900, 900.0);  // back after 400 ms: two switches
  const nlohmann::json j = nlohmann::json::parse(ToJson(s));
  ASSERT_EQ(j["instance_covers"].size(), 1u) << j.dump(1);
  const nlohmann::json& c = j["instance_covers"][0];
  EXPECT_EQ(c["stage"], "phase2");
  EXPECT_EQ(c["owner"], 10);
  EXPECT_EQ(c["by"], 5);
  EXPECT_EQ(c["tick"], 100);
  EXPECT_EQ(c["ticks"], 2);
  EXPECT_NEAR(c["ms"].get<double>(), 4.0, 1e-9);
  ASSERT_EQ(j["instance_switches"].size(), 3u);
  EXPECT_EQ(j["instance_switches"][0]["stage"], "estimator");
  EXPECT_EQ(j["instance_switches"][1]["tick"], 500);
  EXPECT_EQ(j["instance_switches"][2]["tick"], 900);
  EXPECT_EQ(j["instance_switch_count"], 5);
  EXPECT_EQ(j["instance_switches_not_kept"], 0);
}

TEST(SimNodeLockstep, RtPauseStaysFivePointsUnderTheKernelsThrottlingLimit) {
  // The default limit, 950 of 1000 ms: RT share 0.90 → idle 1/0.9 − 1 of the busy time.
  EXPECT_NEAR(LockstepRtPauseFor(950000, 1000000), 1.0 / 0.9 - 1.0, 1e-12);
  const double p = LockstepRtPauseFor(950000, 1000000);
  EXPECT_NEAR(1.0 / (1.0 + p), 0.90, 1e-12);  // busy share of each paused tick
  EXPECT_NEAR(LockstepRtPauseFor(500000, 1000000), 1.0 / 0.45 - 1.0, 1e-12);
  EXPECT_EQ(LockstepRtPauseFor(-1, 1000000), 0.0);  // throttling off
  EXPECT_EQ(LockstepRtPauseFor(950000, 0), 0.0);
  EXPECT_GT(LockstepRtPauseFor(10000, 1000000), 1.0);  // a tiny RT budget: idle most of the time
}

TEST(SimNodeLockstep, RtPauseIdlesThatFractionOfEveryTick) {
  // With a pause of 1, every tick idles at least as long as its state took to
  // come back as a command, so the run lasts at least twice their sum.
  SimNodeOptions o = Options();
  o.lockstep_rt_pause = 1.0;
  Rig run(78, 0.3, o, Torques::kController);
  const SimSummary s = run.Go();
  ASSERT_EQ(s.verdict, RunVerdict::kStood) << s.reason;
  EXPECT_EQ(s.lockstep_rt_pause, 1.0);
  double round_trips_s = 0.0;
  for (long k = 1; k < s.ticks; ++k) {
    round_trips_s += 1e-6 * run.row(k).latency_us[kStateToCommand];
  }
  EXPECT_GT(round_trips_s, 0.0);
  EXPECT_GE(s.wall_s, 2.0 * round_trips_s);
  // Without it (not under an RT policy here, or told 0) nothing idles.
  SimNodeOptions none = Options();
  none.lockstep_rt_pause = 0.0;
  Rig plain(79, 0.05, none, Torques::kController);
  EXPECT_EQ(plain.Go().lockstep_rt_pause, 0.0);
}

TEST(SimNodeLockstep, MaxRtfKeepsTheRunNoFasterThanThatOnTheWallClock) {
  // The in-process controller answers in microseconds: unpaced, 0.3 s pass
  // in about 0.1 s. At most 0.75 times real time: at least 0.4 s of wall clock.
  SimNodeOptions o = Options();
  o.lockstep_max_rtf = 0.75;
  Rig run(75, 0.3, o, Torques::kController);
  const SimSummary s = run.Go();
  ASSERT_EQ(s.verdict, RunVerdict::kStood) << s.reason;
  EXPECT_EQ(s.lockstep_max_rtf, 0.75);
  EXPECT_GE(s.wall_s, 0.4 - 0.002);
  EXPECT_LE(s.real_time_factor, 0.75 + 0.01);
  EXPECT_EQ(s.missed_ticks, 0);
}

TEST(SimNodeLockstep, MissingCommandIsCountedAndZeroTorqueApplied) {
  SimNodeOptions o = Options();
  o.command_timeout_ms = 30;
  Rig run(62, 0.2, o, Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick >= 50 && tick <= 52) a.send = false;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 200);
  EXPECT_EQ(s.missed_ticks, 3);
  EXPECT_EQ(s.max_consecutive_missed, 3);
  EXPECT_EQ(s.normal, 197);
  for (long k : {50, 51, 52}) {
    EXPECT_EQ(run.row(k).use, CommandUse::kMissed) << k;
    EXPECT_EQ(run.row(k).mode, -1);
    EXPECT_TRUE(AllZero(run.row(k), run.nq())) << k;
    EXPECT_TRUE(std::isnan(run.row(k).latency_us[kStateToCommand]));
  }
  EXPECT_EQ(run.row(49).use, CommandUse::kOnTime);
  EXPECT_FALSE(AllZero(run.row(49), run.nq()));
  EXPECT_EQ(run.row(53).use, CommandUse::kOnTime);
  EXPECT_FALSE(AllZero(run.row(53), run.nq()));
}

TEST(SimNodeLockstep, CommandForAnotherTickIsStaleAndNotApplied) {
  SimNodeOptions o = Options();
  o.command_timeout_ms = 30;
  Rig run(63, 0.1, o, Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick == 40) a.tick = 39;     // an old tick
    if (tick == 60) a.tick = 5000;   // a tick from nowhere
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 100);
  EXPECT_EQ(s.stale_commands, 2);
  EXPECT_EQ(s.missed_ticks, 2);
  for (long k : {40, 60}) {
    EXPECT_EQ(run.row(k).use, CommandUse::kMissed) << k;
    EXPECT_TRUE(AllZero(run.row(k), run.nq())) << k;
  }
  EXPECT_EQ(run.row(39).use, CommandUse::kOnTime);
  EXPECT_EQ(run.row(41).use, CommandUse::kOnTime);
}

TEST(SimNodeLockstep, ACommandForTheNextTickIsKeptUntilThatTickIsAwaited) {
  // State 40 answered as tick 41: the answer to a state 41 that came before
  // ours (a rogue's). Tick 40 goes without a command; 41 takes the early one
  // at once, and the answer to our own state 41 is stale (or a duplicate,
  // when it comes before the simulator stepped; or never sent: the fake
  // answers the newest state it has, and state 42 came right after 41).
  SimNodeOptions o = Options();
  o.command_timeout_ms = 30;
  Rig run(67, 0.1, o, Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick == 40) a.tick = 41;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 100);
  EXPECT_EQ(s.early_commands, 1);
  EXPECT_EQ(s.missed_ticks, 1);
  EXPECT_LE(s.stale_commands + s.duplicate_commands, 1);
  EXPECT_EQ(run.row(40).use, CommandUse::kMissed);
  EXPECT_EQ(run.row(41).use, CommandUse::kOnTime);
  EXPECT_FALSE(AllZero(run.row(41), run.nq()));
}

TEST(SimNodeLockstep, NonFiniteTorqueAndUnknownModeAreRejected) {
  SimNodeOptions o = Options();
  o.command_timeout_ms = 30;
  Rig run(64, 0.1, o, Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick == 30) a.nan = true;
    if (tick == 60) a.mode = 7;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 100);
  EXPECT_EQ(s.rejected_commands, 2);
  EXPECT_EQ(s.missed_ticks, 2);
  for (long k : {30, 60}) {
    EXPECT_EQ(run.row(k).use, CommandUse::kMissed) << k;
    EXPECT_TRUE(AllZero(run.row(k), run.nq())) << k;
  }
  for (long k = 0; k < s.ticks; ++k) {
    for (Index j = 0; j < run.nq(); ++j) {
      ASSERT_TRUE(std::isfinite(run.row(k).tau[static_cast<std::size_t>(j)]));
    }
  }
}

TEST(SimNodeLockstep, ModesAndSolverFailuresAreCounted) {
  Rig run(65, 0.1, Options(), Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick % 10 == 1) a.mode = 1, a.reason = 1;                          // fallback
    if (tick % 10 == 2) a.mode = 2, a.reason = 3, a.phase1_status = 99;   // safe, no input
    if (tick % 10 == 3) a.mode = 2, a.reason = 4, a.phase1_status = 2;    // phase I failed
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 100);
  EXPECT_EQ(s.fallback, 10);
  EXPECT_EQ(s.safe, 20);
  EXPECT_EQ(s.normal, 70);
  EXPECT_EQ(s.safe_ticks, 20);
  EXPECT_EQ(s.fallback_ticks, 10);
  EXPECT_EQ(s.solver_failures, 10);
  EXPECT_EQ(run.row(12).mode, 2);
  EXPECT_EQ(run.row(12).reason, 3);
}

TEST(SimNodeLockstep, CommandZeroInSafeModeForWantOfInputsIsNotTheControllerYet) {
  // At start-up actuation may answer state 0 before the chain has it (safe
  // mode, inputs stale): the simulator sends state 0 again until a command
  // with the chain's solutions comes, and starts with that one.
  std::atomic<int> answers_to_zero{0};
  Rig run(83, 0.05, Options(), Torques::kPd, [&](std::uint64_t tick, Answer& a) {
    if (tick == 0 && answers_to_zero.fetch_add(1) < 3) a.mode = 2, a.reason = 3, a.phase1_status = 99;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 50) << s.reason;
  EXPECT_EQ(s.safe_ticks, 0);
  EXPECT_EQ(run.row(0).mode, 0);
  EXPECT_GE(answers_to_zero.load(), 4);
  // Counted, not hidden: each safe answer that reached the simulator before
  // the start (under ASan one that was written before its reader matched
  // did not; the CI run of 2026-12-24 saw 0 of 3 arrive).
  EXPECT_LE(s.startup_safe_commands, 3);
  EXPECT_EQ(s.commands_received, 50 + s.duplicate_commands + s.startup_safe_commands);
  EXPECT_GE(s.startup_s, 3 * 0.9e-3 * SimNodeOptions().start_resend_ms)
      << "state 0 again at the re-send period";
}

TEST(SimNodeLockstep, OnlySafeAnswersToStateZeroStartTheRunAtTheStartTimeout) {
  SimNodeOptions o = Options();
  o.start_timeout = 0.3;
  Rig run(84, 0.05, o, Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick == 0) a.mode = 2, a.reason = 3, a.phase1_status = 99;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 50) << s.reason;
  EXPECT_EQ(run.row(0).mode, 2);
  EXPECT_GE(s.startup_s, 0.25);
  EXPECT_LT(s.startup_s, 1.0);
}

TEST(SimNodeLockstep, ControllerLostEndsTheRun) {
  SimNodeOptions o = Options();
  o.command_timeout_ms = 5;
  o.max_missed = 5;
  Rig run(66, 1.0, o, Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick >= 20) a.send = false;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.verdict, RunVerdict::kControllerLost) << s.reason;
  EXPECT_EQ(ExitCode(s.verdict), kExitNotStood);
  EXPECT_EQ(s.ticks, 25);
  EXPECT_EQ(s.missed_ticks, 5);
}

TEST(SimNodeRealtime, EveryCommandLateIsNotALostController) {
  // Every answer 1.5 ms after its state (a link whose round trip exceeds
  // h): no tick gets its command in time, but a late one comes every tick
  // or two and is applied. That is a slow controller, not a lost one: the
  // run goes on. Then the fake goes quiet after tick 500, and max_missed
  // ticks without any new command end the run. (Before, every late tick
  // counted toward max_missed and such a run ended at tick max_missed.)
  SimNodeOptions o = Options(Timing::kRealtime);
  o.max_missed = 100;  // 100 ms: far above a loaded host's stalls here
  Rig run(72, 1.0, o, Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick > 0) a.delay_us = 1500;
    if (tick > 500) a.send = false;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.verdict, RunVerdict::kControllerLost) << s.reason;
  // Lost only after the silence: at least 500 ticks ran, and the last
  // max_missed of them applied no new command.
  EXPECT_GE(s.ticks, 500 + o.max_missed) << s.reason;
  EXPECT_LT(s.ticks, 1000);
  EXPECT_GT(s.late_applied, 100);
  EXPECT_EQ(s.max_consecutive_missed, o.max_missed);
  std::printf("realtime, every answer 1.5 ms late, quiet after tick 500: %ld ticks, late %ld, "
              "late applied %ld, missed %ld, overruns %ld (%s)\n",
              s.ticks, s.late_commands, s.late_applied, s.missed_ticks, s.overruns,
              s.reason.c_str());
}

TEST(SimNode, NoControllerWithinTheStartTimeout) {
  const config::StandConfig c = Config(0.1);
  bus::Bus b(BusOn(67));
  SimNodeOptions o = Options();
  o.start_timeout = 0.3;
  SimNode node(c, b, o);
  const auto t0 = std::chrono::steady_clock::now();
  const SimSummary s = node.Run();
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(s.verdict, RunVerdict::kNoController);
  EXPECT_EQ(ExitCode(s.verdict), 1);
  EXPECT_NE(s.reason.find("controller not found: no command for tick 0 within 0.3 s"),
            std::string::npos)
      << s.reason;
  EXPECT_EQ(s.ticks, 0);
  EXPECT_GE(waited, 0.3);
  EXPECT_LT(waited, 1.5);
}

TEST(SimNode, BadOptionsAreInputErrors) {
  const config::StandConfig c = Config(0.1);
  bus::Bus b(BusOn(68));
  SimNodeOptions o = Options();
  o.max_missed = 0;
  EXPECT_THROW(SimNode(c, b, o), bus::InputError);
  o = Options();
  o.duration = 0.0;
  EXPECT_THROW(SimNode(c, b, o), bus::InputError);
  o = Options();
  o.lockstep_max_rtf = -1.0;
  EXPECT_THROW(SimNode(c, b, o), bus::InputError);
  o = Options();
  o.duration = 1e9;  // 10^12 ticks: petabytes of telemetry rows
  try {
    SimNode node(c, b, o);
    FAIL() << "no InputError for a duration whose rows do not fit in memory";
  } catch (const bus::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("telemetry row"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--duration"), std::string::npos) << e.what();
  }
  config::StandConfig bad = c;
  bad.model_path = "/nonexistent.urdf";
  try {
    SimNode node(bad, b, Options());
    FAIL() << "no InputError";
  } catch (const bus::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent.urdf"), std::string::npos) << e.what();
  }
}

TEST(SimNodeLockstep, StopRequestInterruptsTheRun) {
  Rig run(69, 1.0, Options(), Torques::kPd);
  const bus::StageCounters& counters = run.node.counters();
  const SimSummary s = run.Go([&] { return counters.last_tick.load() >= 50; });
  EXPECT_EQ(s.verdict, RunVerdict::kInterrupted);
  EXPECT_EQ(ExitCode(s.verdict), 1);
  EXPECT_GE(s.ticks, 51);
  EXPECT_LT(s.ticks, 60);
}

TEST(SimNodeLockstep, TelemetryCsvAndSummaryJson) {
  Rig run(70, 0.1, Options(), Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick == 10) a.send = false;
  });
  SimNodeOptions o = Options();
  const SimSummary s = run.Go();
  const std::string path = ::testing::TempDir() + "sim_node_telemetry.csv";
  run.node.WriteTelemetryCsv(path);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("tick,t,base_z,height_error,tilt_deg,mode,reason,command,"
                         "state_to_command_us,estimator_us,phase1_us,phase2_us,actuation_us,"
                         "hop_state_us,hop_problem_us,hop_phase1_us,hop_phase2_us,hop_command_us,"
                         "tau_LF_HAA,",
                         0),
            0u)
      << header;
  EXPECT_NE(header.find(",tau_RH_KFE,base_x,base_y,budget_us"), std::string::npos)
      << "joints by name, then the base and the answer budget";
  long lines = 0;
  std::string line, row10;
  while (std::getline(in, line)) {
    if (lines == 10) row10 = line;
    ++lines;
    std::size_t commas = 0;
    for (char ch : line) commas += ch == ',' ? 1 : 0;
    ASSERT_EQ(commas, 8u + kMetricCount + 12u + 3u - 1u) << line;
    EXPECT_EQ(line.substr(line.size() - 4), ",nan") << "no answer budget in lockstep: " << line;
  }
  EXPECT_EQ(lines, 100);
  EXPECT_EQ(row10.rfind("10,0.010000,", 0), 0u) << row10;
  EXPECT_NE(row10.find(",-1,-1,1,nan,"), std::string::npos) << row10;

  const nlohmann::json j = nlohmann::json::parse(ToJson(s));
  for (const char* key :
       {"verdict", "reason", "robot", "timing", "ticks", "simulated_s", "wall_s",
        "real_time_factor", "base_height_error_m", "tilt_deg", "foot_slip_m",
        "foot_slip_window_s", "foot_slip_stance_m",
        "max_dtau_dt_Nm_per_s", "max_dtau_dt_joint", "max_dtau_dt_t_s", "latency", "missed_ticks",
        "late_commands", "stale_commands", "rejected_commands", "overruns", "modes",
        "solver_failures", "safe_ticks", "fallback_ticks"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (int m = 0; m < kMetricCount; ++m) {
    const auto& l = j["latency"][MetricName(m)];
    EXPECT_EQ(l["count"].get<long>(), 98) << MetricName(m);  // ticks 1..99 but 10
    EXPECT_TRUE(l.contains("median_us") && l.contains("p99_us") && l.contains("max_us"));
  }
  EXPECT_EQ(j["timing"], "lockstep");
  EXPECT_EQ(j["missed_ticks"].get<long>(), 1);
  EXPECT_EQ(j["modes"]["normal"].get<long>(), 99);
}

TEST(SimNodeLockstep, TickPathAllocatesNothingBeyondStepAndWrite) {
  // Allocations on the simulator's thread per tick, from the growth between
  // a short and a longer run (setup and summary cost the same in both),
  // against what Simulator::Step (the same torques replayed on a fresh
  // simulator: the same trajectory) and Writer::Write (to the same matched
  // reader) allocate by themselves. SimNode's own code must add nothing.
  std::size_t counts[2] = {0, 0};
  long ticks[2] = {0, 0};
  double step_per_tick = 0.0, write_per_tick = 0.0;
  const double durations[2] = {0.1, 0.5};
  for (int i = 0; i < 2; ++i) {
    Rig run(71 + i, durations[i], Options(), Torques::kPd);
    std::size_t n = 0;
    {
      CountAllocations count;
      const SimSummary s = run.Go();
      n = count.count();
      ticks[i] = s.ticks;
      EXPECT_EQ(s.missed_ticks, 0);
    }
    counts[i] = n;
    if (i == 1) {
      Simulator replay(run.setup.model, run.config.simulator);
      replay.Reset(run.setup.nominal);
      VectorX tau(run.nq());
      CountAllocations count;
      for (long k = 0; k < ticks[i]; ++k) {
        for (Index j = 0; j < run.nq(); ++j) tau[j] = run.row(k).tau[static_cast<std::size_t>(j)];
        replay.Step(tau);
      }
      step_per_tick = static_cast<double>(count.count()) / static_cast<double>(ticks[i]);
      bus::Writer<msg::RobotState> w = run.sim_bus.MakeWriter<msg::RobotState>();
      msg::RobotState state;
      for (int k = 0; k < 20; ++k) w.Write(state);
      CountAllocations writes;
      for (int k = 0; k < 200; ++k) w.Write(state);
      write_per_tick = static_cast<double>(writes.count()) / 200.0;
    }
  }
  const double per_tick = static_cast<double>(counts[1] - std::min(counts[1], counts[0])) /
                          static_cast<double>(ticks[1] - ticks[0]);
  std::printf("allocations per tick: SimNode::Run %.1f = Simulator::Step %.1f + Writer::Write "
              "%.1f + %.1f\n",
              per_tick, step_per_tick, write_per_tick, per_tick - step_per_tick - write_per_tick);
  // Margin: the run measures about 1.0 more per tick than Step + Write
  // measured apart (2026-12-15: +0.9 to +1.1 alone, +1.24 under a parallel
  // ctest; the same before and after the last SimNode changes). The suspect is
  // Fast DDS's write path, whose allocations depend on the reader's acks and
  // heartbeats (10 per write idle); not pinned down. A per-tick allocation
  // of SimNode's own would add at least 1 more.
  EXPECT_LE(per_tick, step_per_tick + write_per_tick + 2.0);
}

TEST(SimNodeRealtime, StepsOnTheWallClockWithNoLateCommandsWhenTheControllerIsFast) {
  Rig run(73, 1.0, Options(Timing::kRealtime), Torques::kPd);
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 1000);
  EXPECT_EQ(s.timing, Timing::kRealtime);
  // 1000 periods of 1 ms (overruns restart the clock, they never shorten it).
  EXPECT_GT(s.wall_s, 0.99);
  EXPECT_LT(s.real_time_factor, 1.01);
  // A fast answer, but on a 2-core machine shared with other tests (and
  // builds): only a sanity bound here; the benchmark measures the real rate.
  EXPECT_LT(s.late_commands, s.ticks / 2);
  EXPECT_EQ(s.late_commands, s.late_arrivals + s.missed_ticks);
  // The answer budget of each tick: the period left after the simulator's
  // wake-up and step, so within [0, h]; h itself after an overrun (the clock
  // restarts at the step's end). Tick 0 answers the start-up state: none.
  const std::vector<TelemetryRow>& rows = run.node.telemetry();
  EXPECT_TRUE(std::isnan(rows[0].budget_us));
  for (long k = 1; k < s.ticks; ++k) {
    const double b = rows[static_cast<std::size_t>(k)].budget_us;
    ASSERT_TRUE(b >= 0.0 && b <= 1000.0 + 1e-6) << "tick " << k << ": budget " << b << " us";
  }
  std::printf("realtime, PD fake: late %ld (%.2f%%), late arrivals %ld, overruns %ld, "
              "state-to-command median %.1f us p99 %.1f us max %.1f us, rtf %.4f\n",
              s.late_commands, 100.0 * static_cast<double>(s.late_commands) / s.ticks,
              s.late_arrivals, s.overruns, s.latency[kStateToCommand].median,
              s.latency[kStateToCommand].p99, s.latency[kStateToCommand].max,
              s.real_time_factor);
}

TEST(SimNodeRealtime, SlowAnswersAreLateAndTheNewestCommandIsHeld) {
  Rig run(74, 1.0, Options(Timing::kRealtime), Torques::kPd, [](std::uint64_t tick, Answer& a) {
    if (tick > 0 && tick % 100 == 0) a.delay_us = 3000;
  });
  const SimSummary s = run.Go();
  EXPECT_EQ(s.ticks, 1000);
  // Each delayed answer is late, and arrives later. Only a simulator that is
  // itself behind (an overrun: on a loaded host, 100-400 of 1000 steps) can
  // find one in time: such ticks are counted, and only with overruns.
  long delayed_in_time = 0;
  for (long k = 100; k < 1000; k += 100) {
    if (run.row(k).use == CommandUse::kOnTime && s.overruns > 0) {
      ++delayed_in_time;
      continue;
    }
    EXPECT_EQ(run.row(k).use, CommandUse::kLateArrived) << k;
  }
  EXPECT_LE(delayed_in_time, s.overruns);
  EXPECT_GE(s.late_commands, 9 - delayed_in_time);
  EXPECT_GE(s.late_arrivals, 9 - delayed_in_time);
  EXPECT_EQ(s.missed_ticks, s.late_commands - s.late_arrivals);
  // A late tick steps with the newest command there is: it holds the torques
  // applied in the tick before, unless a command came late since (then those,
  // counted in late_applied). So the torques change at exactly late_applied
  // of the late ticks.
  long changed = 0;
  for (long k = 1; k < s.ticks; ++k) {
    const TelemetryRow& r = run.row(k);
    if (r.use == CommandUse::kOnTime) continue;
    ASSERT_TRUE(r.use == CommandUse::kLate || r.use == CommandUse::kLateArrived) << k;
    bool same = true;
    for (Index j = 0; j < run.nq(); ++j) {
      same = same && r.tau[static_cast<std::size_t>(j)] == run.row(k - 1).tau[static_cast<std::size_t>(j)];
    }
    if (!same) ++changed;
  }
  // (Whether a late command gets applied depends on the host's timing: 0 here
  // when idle, 1 or more under load; the realtime set applies hundreds.)
  EXPECT_EQ(changed, s.late_applied);
  // The late answers' latencies are in the statistics (beyond one period).
  EXPECT_GT(s.latency[kStateToCommand].max, 2500.0);
  std::printf("realtime, 3 ms delay every 100th tick: late %ld, late arrivals %ld, missed %ld, "
              "overruns %ld, delayed answers in time (simulator behind) %ld\n",
              s.late_commands, s.late_arrivals, s.missed_ticks, s.overruns, delayed_in_time);
}

}  // namespace
}  // namespace stance::sim
