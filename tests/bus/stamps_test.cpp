// RepeatFilter (stamps.hpp): a stage drops a re-send of the sample it just
// took and that tick from another instance; the same instance's fresh stamp
// or another tick is new.
#include "stance/bus/stamps.hpp"

#include <gtest/gtest.h>

namespace stance::bus {
namespace {

msg::TickHeader Header(std::uint64_t tick, std::uint32_t instance, std::int64_t published_ns) {
  msg::TickHeader h;
  BeginTick(h, tick, 1e-3 * static_cast<double>(tick));
  StampReceived(h, Stage::kEstimator, published_ns - 1000, instance);
  h.published_ns()[static_cast<std::size_t>(Stage::kEstimator)] = published_ns;
  return h;
}

TEST(RepeatFilter, TheTickTakenAgainIsARepeatUnlessItsInstanceSentItAnew) {
  RepeatFilter filter(Stage::kEstimator);
  EXPECT_FALSE(filter.IsRepeat(Header(7, 10, 5000)));  // first sample
  EXPECT_EQ(filter.switched_from(), 0u);
  EXPECT_TRUE(filter.IsRepeat(Header(7, 10, 5000)));   // re-sent by the same instance
  EXPECT_TRUE(filter.IsRepeat(Header(7, 10, 5000)));   // and again
  // The standby's output of the same tick (re-sent on a release, or a flap)
  // was computed from the same input: taken already.
  EXPECT_TRUE(filter.IsRepeat(Header(7, 5, 5200)));
  // The same instance publishing the tick again with a fresh stamp is new
  // (the simulator's start-up repeat of tick 0 is computed again down the
  // chain)...
  EXPECT_FALSE(filter.IsRepeat(Header(7, 10, 9000)));
  EXPECT_TRUE(filter.IsRepeat(Header(7, 5, 9100)));  // ...and remembered with its stamp
  // The next tick is new from whichever instance: the standby's, after a
  // failover, and then the primary's tick after it is not its tick again.
  EXPECT_FALSE(filter.IsRepeat(Header(8, 5, 9500)));
  EXPECT_EQ(filter.switched_from(), 10u) << "the input came from instance 5 after 10";
  EXPECT_TRUE(filter.IsRepeat(Header(8, 10, 9400)));
  EXPECT_FALSE(filter.IsRepeat(Header(9, 10, 9900)));
  EXPECT_EQ(filter.switched_from(), 5u);
  EXPECT_FALSE(filter.IsRepeat(Header(10, 10, 10900)));
  EXPECT_EQ(filter.switched_from(), 0u);
  // Only the upstream stage's stamps count: the others may differ.
  msg::TickHeader h = Header(10, 10, 10900);
  h.published_ns()[static_cast<std::size_t>(Stage::kSimulator)] = 123;
  EXPECT_TRUE(filter.IsRepeat(h));
}

TEST(RepeatFilter, EachUpstreamStageIsReadFromItsOwnStamps) {
  RepeatFilter from_phase1(Stage::kPhase1);
  msg::TickHeader h = Header(3, 10, 4000);  // stamps of the estimator only
  StampReceived(h, Stage::kPhase1, 4100, 10);
  h.published_ns()[static_cast<std::size_t>(Stage::kPhase1)] = 4200;
  EXPECT_FALSE(from_phase1.IsRepeat(h));
  h.published_ns()[static_cast<std::size_t>(Stage::kEstimator)] = 4001;  // not its upstream
  EXPECT_TRUE(from_phase1.IsRepeat(h));
  h.published_ns()[static_cast<std::size_t>(Stage::kPhase1)] = 4300;  // Phase I sent it anew
  EXPECT_FALSE(from_phase1.IsRepeat(h));
}

}  // namespace
}  // namespace stance::bus

namespace stance::bus {
namespace {

using Verdict = TickGate::Verdict;

TEST(TickGate, TakesRisingTicksAndRepeatsAndRefusesOlderOnes) {
  TickGate gate;
  EXPECT_EQ(gate.Admit(7), Verdict::kTake);  // the first tick anchors
  EXPECT_EQ(gate.Admit(8), Verdict::kTake);
  EXPECT_EQ(gate.Admit(8), Verdict::kTake);  // a repeat: the stage decides
  EXPECT_EQ(gate.Admit(5), Verdict::kStale);
  EXPECT_EQ(gate.Admit(8 + TickGate::kDefaultMaxJump), Verdict::kTake);  // a skip within the bound
  EXPECT_EQ(gate.last(), 8 + TickGate::kDefaultMaxJump);
  EXPECT_EQ(gate.Admit(9 + 2 * TickGate::kDefaultMaxJump), Verdict::kJump);  // beyond it
  EXPECT_EQ(gate.resyncs(), 0u);
}

TEST(TickGate, OneFarFutureTickIsRefusedAndTheRealTicksGoOn) {
  // The stray sample: tick 10¹² once; before the gate every later
  // real tick was stale and the set never recovered.
  TickGate gate;
  for (std::uint64_t k = 0; k < 100; ++k) ASSERT_EQ(gate.Admit(k), Verdict::kTake);
  EXPECT_EQ(gate.Admit(1000000000000ull), Verdict::kJump);
  for (std::uint64_t k = 100; k < 200; ++k) EXPECT_EQ(gate.Admit(k), Verdict::kTake) << k;
  EXPECT_EQ(gate.resyncs(), 0u);
}

TEST(TickGate, AStrayPastTickIsStaleAndChangesNothing) {
  TickGate gate;
  for (std::uint64_t k = 1000; k < 1010; ++k) gate.Admit(k);
  EXPECT_EQ(gate.Admit(3), Verdict::kStale);
  EXPECT_EQ(gate.Admit(1010), Verdict::kTake);
}

TEST(TickGate, ARestartedSimulatorIsFollowedAfterResyncAfterTicks) {
  TickGate gate(1000, 25);
  for (std::uint64_t k = 0; k < 5000; ++k) gate.Admit(k);
  // The simulator restarts: tick 0 repeated at start-up, then 1, 2, ...
  int refused = 0;
  std::uint64_t k = 0;
  for (int repeat = 0; repeat < 3; ++repeat) refused += gate.Admit(0) == Verdict::kStale;
  while (!gate.resynchronized()) {
    const Verdict v = gate.Admit(++k);
    if (!gate.resynchronized()) {
      ASSERT_EQ(v, Verdict::kStale) << k;
      ++refused;
    }
    ASSERT_LT(k, 100u);
  }
  EXPECT_EQ(refused, 24);  // the 25th of the steady sequence (0, 0, 0, 1, ..., 22) is taken
  EXPECT_EQ(k, 22u);
  EXPECT_EQ(gate.last(), k);
  EXPECT_EQ(gate.resyncs(), 1u);
  EXPECT_EQ(gate.Admit(k + 1), Verdict::kTake);
  EXPECT_FALSE(gate.resynchronized());
}

TEST(TickGate, RefusedTicksThatJumpAboutNeverTakeOver) {
  // Hostile ticks in no order: each starts a new refused run.
  TickGate gate(1000, 25);
  for (std::uint64_t k = 0; k < 10; ++k) gate.Admit(k);
  std::uint64_t far = 1000000000000ull;
  for (int i = 0; i < 500; ++i) {
    far = i % 2 ? far + 5000 : far - 3000;  // back and forth, steps beyond the bound
    EXPECT_NE(gate.Admit(far), Verdict::kTake) << i;
  }
  EXPECT_EQ(gate.resyncs(), 0u);
  EXPECT_EQ(gate.Admit(10), Verdict::kTake);
}

TEST(TickGate, AFarFutureSequenceIsFollowedAndTheRealOneReturnsAfterIt) {
  // A rogue writer owning the topic with its own steady ticks: followed after
  // 25 of them (it is the only source the stage sees); when it stops, the
  // real ticks take over again after 25.
  TickGate gate(1000, 25);
  for (std::uint64_t k = 0; k < 100; ++k) gate.Admit(k);
  const std::uint64_t far = 1000000000000ull;
  for (std::uint64_t i = 0; i < 24; ++i) EXPECT_EQ(gate.Admit(far + i), Verdict::kJump);
  EXPECT_EQ(gate.Admit(far + 24), Verdict::kTake);
  for (std::uint64_t k = 100; k < 124; ++k) EXPECT_EQ(gate.Admit(k), Verdict::kStale);
  EXPECT_EQ(gate.Admit(124), Verdict::kTake);
  EXPECT_EQ(gate.resyncs(), 2u);
}

}  // namespace
}  // namespace stance::bus
