// StageInput (stage_input.hpp): the first steps of every stage's input
// callback, without DDS. What it counts, what it drops, which lines it logs
// (the stage reports and deploy/bench-set read them), and that a tick
// allocates nothing.
#include "stance/bus/stage_input.hpp"

#include <gtest/gtest.h>

#include <string>

#include "stance/core/allocation_counter.hpp"

namespace stance::bus {
namespace {

using ::testing::internal::CaptureStderr;
using ::testing::internal::GetCapturedStderr;

/// A header of `tick` as stage `from` published it, as instance `instance`.
msg::TickHeader From(Stage from, std::uint64_t tick, std::uint32_t instance,
                     std::int64_t published_ns) {
  msg::TickHeader h;
  BeginTick(h, tick, 1e-3 * static_cast<double>(tick));
  StampReceived(h, from, published_ns - 100, instance);
  h.published_ns()[static_cast<std::size_t>(from)] = published_ns;
  return h;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(StageInput, CountsEveryInputAndDropsStaleTicksAndReSends) {
  StageCounters n;
  StageInput input(n, "contact_problem", Stage::kEstimator);
  EXPECT_TRUE(input.Take(From(Stage::kEstimator, 5, 10, 1000), 1100));
  EXPECT_FALSE(input.Take(From(Stage::kEstimator, 5, 10, 1000), 1200)) << "a re-send";
  EXPECT_FALSE(input.Take(From(Stage::kEstimator, 5, 5, 1050), 1300)) << "the standby's tick 5";
  EXPECT_FALSE(input.Take(From(Stage::kEstimator, 4, 10, 900), 1400)) << "older";
  EXPECT_TRUE(input.Take(From(Stage::kEstimator, 5, 10, 2000), 2100)) << "sent anew";
  EXPECT_TRUE(input.Take(From(Stage::kEstimator, 6, 10, 3000), 3100));
  EXPECT_EQ(n.inputs.load(), 6u);
  EXPECT_EQ(n.repeats.load(), 2u);
  EXPECT_EQ(n.stale.load(), 1u);
  EXPECT_EQ(n.tick_jumps.load(), 0u);
  EXPECT_EQ(n.outputs.load() + n.mismatched.load() + n.last_tick.load(), 0u)
      << "the output's counters are the stage's";
}

TEST(StageInput, TheSimulatorsRepeatedTickIsTakenAgain) {
  // The simulator repeats tick 0 until the chain answers (same instance,
  // same stamps when a Republisher re-sends): an input without an upstream
  // stage takes every admitted tick.
  StageCounters n;
  StageInput input(n, "robot_state");
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(input.Take(From(Stage::kSimulator, 0, 1, 500), 600));
  EXPECT_EQ(n.inputs.load(), 3u);
  EXPECT_EQ(n.repeats.load(), 0u);
}

TEST(StageInput, LogsAJumpOnceInAThousandAndANewTickSequence) {
  StageCounters n;
  StageInput input(n, "robot_state");
  for (std::uint64_t k = 0; k < 5000; ++k) ASSERT_TRUE(input.Take(From(Stage::kSimulator, k, 1, 1), 2));
  CaptureStderr();
  EXPECT_FALSE(input.Take(From(Stage::kSimulator, 1000000000000ull, 1, 1), 2));
  EXPECT_FALSE(input.Take(From(Stage::kSimulator, 3000000000000ull, 1, 1), 2));
  std::string log = GetCapturedStderr();
  EXPECT_TRUE(Contains(log, "WARN robot_state: tick 1000000000000 refused, 999999995001 ahead of "
                            "the last taken (4999)"))
      << log;
  EXPECT_FALSE(Contains(log, "3000000000000")) << "only the first of 1000 is logged: " << log;
  EXPECT_EQ(n.tick_jumps.load(), 2u);
  // A restarted simulator: 25 steady ticks from 0 are refused as stale but
  // the 25th is followed (TickGate's default), once, logged.
  CaptureStderr();
  int taken = 0;
  for (std::uint64_t k = 0; k < 25; ++k) taken += input.Take(From(Stage::kSimulator, k, 1, 1), 2);
  log = GetCapturedStderr();
  EXPECT_EQ(taken, 1);
  EXPECT_EQ(n.stale.load(), 24u);
  EXPECT_EQ(n.resyncs.load(), 1u);
  EXPECT_TRUE(Contains(log, "WARN robot_state: following a new tick sequence from tick 24 (the "
                            "last taken was 4999)"))
      << log;
}

TEST(StageInput, LogsTheInstanceItsInputComesFromWhenThatChanges) {
  StageCounters n;
  StageInput input(n, "contact_problem", Stage::kEstimator);
  CaptureStderr();
  ASSERT_TRUE(input.Take(From(Stage::kEstimator, 7, 10, 1000), 1100));
  ASSERT_TRUE(input.Take(From(Stage::kEstimator, 8, 5, 2000), 2100));  // the standby's
  ASSERT_TRUE(input.Take(From(Stage::kEstimator, 9, 5, 3000), 3100));
  const std::string log = GetCapturedStderr();
  EXPECT_TRUE(Contains(log, "INFO input from estimator: instance 10 -> 5 at tick 8, taken at 2100 ns"))
      << log;
  EXPECT_EQ(log.find("input from"), log.rfind("input from")) << "one line: " << log;
}

TEST(StageInput, WithATickJoinTheJoinAdmitsAndEachInputFiltersItsOwnReSends) {
  // Phase II: both inputs lead one tick sequence.
  StageCounters n;
  TickJoin<2> join;
  StageInput problems(n, "phase2 inputs", Stage::kEstimator);
  StageInput solutions(n, "phase2 inputs", Stage::kPhase1);
  ASSERT_TRUE(problems.Take(join, 0, From(Stage::kEstimator, 3, 10, 100), 150));
  join.Put(0, 3, 150);
  ASSERT_TRUE(solutions.Take(join, 1, From(Stage::kPhase1, 4, 10, 300), 350));
  join.Put(1, 4, 350);
  EXPECT_FALSE(problems.Take(join, 0, From(Stage::kEstimator, 3, 10, 100), 400))
      << "older than tick 4 on the other input";
  EXPECT_FALSE(solutions.Take(join, 1, From(Stage::kPhase1, 4, 10, 300), 450)) << "a re-send";
  EXPECT_EQ(n.inputs.load(), 4u);
  EXPECT_EQ(n.stale.load(), 1u);
  EXPECT_EQ(n.repeats.load(), 1u);
  // Actuation: a following input is stale after its tick's output, never a jump.
  StageCounters a;
  TickJoin<2> follow(1u << 0);
  StageInput state(a, "robot_state"), solution(a, "phase2_solution");
  ASSERT_TRUE(state.Take(follow, 0, From(Stage::kSimulator, 8, 1, 10), 20));
  follow.Put(0, 8, 20);
  follow.Consume();
  EXPECT_FALSE(solution.Take(follow, 1, From(Stage::kPhase2, 8, 10, 30), 40));
  EXPECT_TRUE(solution.Take(follow, 1, From(Stage::kPhase2, 1000000000000ull, 10, 30), 40));
  EXPECT_EQ(a.stale.load(), 1u);
  EXPECT_EQ(a.tick_jumps.load(), 0u);
}

TEST(StageInput, TakeAllocatesNothing) {
  StageCounters n;
  StageInput one(n, "contact_problem", Stage::kEstimator);
  TickJoin<2> join;
  StageInput a(n, "phase2 inputs", Stage::kEstimator), b(n, "phase2 inputs", Stage::kPhase1);
  msg::TickHeader h = From(Stage::kEstimator, 0, 10, 1);
  StampReceived(h, Stage::kPhase1, 2, 10);
  CountAllocations count;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    h.tick(k);
    h.published_ns()[static_cast<std::size_t>(Stage::kEstimator)] = static_cast<std::int64_t>(k);
    h.published_ns()[static_cast<std::size_t>(Stage::kPhase1)] = static_cast<std::int64_t>(k);
    one.Take(h, 5);
    one.Take(h, 6);  // a repeat
    if (a.Take(join, 0, h, 7)) join.Put(0, k, 7);
    if (b.Take(join, 1, h, 8)) join.Put(1, k, 8);
    if (join.Complete()) join.Consume();
  }
  EXPECT_EQ(count.count(), 0u);
  EXPECT_EQ(n.repeats.load(), 1000u);
}

TEST(StageInput, InputCountsNameEachReadersSamplesAndTheMostWritersItMatched) {
  ReaderCounters states, phase1;
  states.samples = 1200;
  states.most_matched_writers = 1;
  phase1.samples = 7;
  phase1.most_matched_writers = 2;
  EXPECT_EQ(InputCounts({{"robot_state", states}, {"phase1", phase1}}),
            "robot_state 1200/1, phase1 7/2");
}

TEST(InputErrors, AsInputRethrowsALoadersErrorAsInputErrorAfterAPrefix) {
  EXPECT_EQ(AsInput([] { return 7; }), 7);
  try {
    AsInput([]() -> int { throw std::runtime_error("robot.json: no such file"); }, "--robot: ");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--robot: robot.json: no such file");
  }
}

}  // namespace
}  // namespace stance::bus
