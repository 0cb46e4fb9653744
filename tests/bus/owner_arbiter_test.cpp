// OwnerRule and OwnerArbiter (owner_arbiter.hpp): a stage's input changes
// instance only when another instance sent a tick the owner did not send in
// time; a late owner, a chain that stops, or the former owner coming back
// move nothing; a stronger new instance (a hot swap) takes over at once.
#include "stance/bus/owner_arbiter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace stance::bus {
namespace {

using Verdict = OwnerRule::Verdict;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint32_t kPrimary = 10, kStandby = 5;

// Starts `rule` with the primary as its owner (its first sample held for the
// takeover time, at t = 0, for tick `tick`).
void StartWith(OwnerRule& rule, std::uint32_t instance, std::uint64_t tick) {
  ASSERT_EQ(rule.OnSample(instance, tick, 0), Verdict::kHold);
  ASSERT_TRUE(rule.Expire(3 * kMs));
  ASSERT_FALSE(rule.switched());
  ASSERT_EQ(rule.owner(), instance);
}

TEST(OwnerRule, AtStartUpTheStrongerOfTheFirstInstancesOwnsWithoutASwitch) {
  // The standby answers first: held; the primary's sample within the
  // takeover time is taken at once and the primary owns the input.
  OwnerRule rule(3 * kMs);
  EXPECT_EQ(rule.OnSample(kStandby, 0, 0), Verdict::kHold);
  EXPECT_EQ(rule.OnSample(kPrimary, 0, 1 * kMs), Verdict::kTake);
  EXPECT_FALSE(rule.switched());
  EXPECT_EQ(rule.owner(), kPrimary);
  EXPECT_FALSE(rule.Expire(10 * kMs));
  EXPECT_EQ(rule.switches(), 0u);
  // The primary first: the standby's sample is dropped, the primary's taken
  // after the takeover time.
  OwnerRule other(3 * kMs);
  EXPECT_EQ(other.OnSample(kPrimary, 0, 0), Verdict::kHold);
  EXPECT_EQ(other.OnSample(kStandby, 0, 1 * kMs), Verdict::kDrop);
  EXPECT_FALSE(other.Expire(3 * kMs - 1));
  EXPECT_TRUE(other.Expire(3 * kMs));
  EXPECT_EQ(other.owner(), kPrimary);
  EXPECT_EQ(other.switches(), 0u);
  // Alone: its next sample makes it the owner, without waiting.
  OwnerRule alone(3 * kMs);
  EXPECT_EQ(alone.OnSample(kStandby, 0, 0), Verdict::kHold);
  EXPECT_EQ(alone.OnSample(kStandby, 1, 1 * kMs), Verdict::kTake);
  EXPECT_EQ(alone.owner(), kStandby);
  EXPECT_EQ(alone.due_ns(), OwnerRule::kNever);
}

TEST(OwnerRule, TheFirstInstanceOwnsAndTheStandbysSameTicksAreDropped) {
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 1);
  EXPECT_EQ(rule.OnSample(kStandby, 1, 3 * kMs), Verdict::kDrop);
  // The standby is faster for tick 2: held, then dropped when the owner's comes in time.
  EXPECT_EQ(rule.OnSample(kStandby, 2, 4 * kMs), Verdict::kHold);
  EXPECT_EQ(rule.due_ns(), 7 * kMs);
  EXPECT_EQ(rule.OnSample(kPrimary, 2, 6 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.due_ns(), OwnerRule::kNever);
  EXPECT_FALSE(rule.Expire(10 * kMs));
  EXPECT_EQ(rule.owner(), kPrimary);
  EXPECT_EQ(rule.switches(), 0u);
}

TEST(OwnerRule, AnOwnerSilentForTheTakeoverTimeAfterTheStandbysTickLosesTheInputForGood) {
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 1);
  rule.OnSample(kStandby, 1, 3 * kMs);
  // The primary dies: the standby's tick 2 is held for 3 ms, then taken.
  EXPECT_EQ(rule.OnSample(kStandby, 2, 4 * kMs), Verdict::kHold);
  EXPECT_FALSE(rule.Expire(7 * kMs - 1));
  EXPECT_TRUE(rule.Expire(7 * kMs));
  EXPECT_TRUE(rule.switched());
  EXPECT_EQ(rule.owner(), kStandby);
  EXPECT_EQ(rule.last_switch().from, kPrimary);
  EXPECT_EQ(rule.last_switch().tick, 2u);
  EXPECT_FALSE(rule.last_switch().by_strength);
  EXPECT_TRUE(rule.IsDemoted(kPrimary));
  // The frozen primary continued: its stale tick 2 and its later ticks are
  // not taken though it is stronger; the standby keeps the input.
  EXPECT_EQ(rule.OnSample(kPrimary, 2, 20 * kMs), Verdict::kDrop);
  EXPECT_EQ(rule.OnSample(kStandby, 3, 21 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.OnSample(kPrimary, 3, 21 * kMs), Verdict::kDrop);
  EXPECT_EQ(rule.switches(), 1u);
}

TEST(OwnerRule, AChainLateAsAWholeMovesNothing) {
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 0);
  std::int64_t now = 3 * kMs;
  for (std::uint64_t tick = 1; tick <= 100; ++tick) {
    // Every fifth tick the whole chain stalls 20 ms (both instances late);
    // the standby answers first half the time.
    now += tick % 5 == 0 ? 20 * kMs : 1 * kMs;
    const bool standby_first = tick % 2 == 0;
    if (standby_first) {
      EXPECT_NE(rule.OnSample(kStandby, tick, now), Verdict::kTake);
    }
    EXPECT_EQ(rule.OnSample(kPrimary, tick, now + 200'000), Verdict::kTake);
    if (!standby_first) {
      EXPECT_EQ(rule.OnSample(kStandby, tick, now + 300'000), Verdict::kDrop);
    }
    EXPECT_FALSE(rule.Expire(now + 400'000));
  }
  EXPECT_EQ(rule.switches(), 0u);
  EXPECT_EQ(rule.owner(), kPrimary);
}

TEST(OwnerRule, AStrongerNewInstanceTakesOverAtItsFirstSampleButNotADemotedOne) {
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 1);
  EXPECT_EQ(rule.OnSample(20, 2, 4 * kMs), Verdict::kTake);  // a hot swap's new instance
  EXPECT_TRUE(rule.switched());
  EXPECT_TRUE(rule.last_switch().by_strength);
  EXPECT_EQ(rule.owner(), 20u);
  // The swapped-in instance dies; the old one's output takes over after 3 ms.
  EXPECT_EQ(rule.OnSample(kPrimary, 3, 5 * kMs), Verdict::kHold);
  EXPECT_TRUE(rule.Expire(8 * kMs));
  EXPECT_EQ(rule.owner(), kPrimary);
  EXPECT_TRUE(rule.IsDemoted(20));
  // Back (after a stall): stronger but demoted, so only by the same rule.
  EXPECT_EQ(rule.OnSample(20, 4, 9 * kMs), Verdict::kHold);
  EXPECT_EQ(rule.OnSample(kPrimary, 4, 10 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.owner(), kPrimary);
}

TEST(OwnerRule, AnOwnersFarFutureTickDoesNotShutTheOthersOut) {
  // A rogue owner's last sample had tick 10^12; the real producer's ticks
  // are far below: another sequence, taken over after the takeover time.
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 500);
  EXPECT_EQ(rule.OnSample(1'000'000, 1'000'000'000'000ULL, 4 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.OnSample(kPrimary, 501, 5 * kMs), Verdict::kHold);
  EXPECT_TRUE(rule.Expire(8 * kMs));
  EXPECT_EQ(rule.owner(), kPrimary);
  // Slightly behind the owner's tick, within TickGate's jump: the owner's already.
  OwnerRule near(3 * kMs);
  StartWith(near, kPrimary, 500);
  EXPECT_EQ(near.OnSample(kStandby, 400, 4 * kMs), Verdict::kDrop);
}

TEST(OwnerRule, TheNewestHeldTickIsHandedOverAndTheWaitCountsFromTheFirst) {
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 1);
  EXPECT_EQ(rule.OnSample(kStandby, 2, 4 * kMs), Verdict::kHold);
  EXPECT_EQ(rule.OnSample(kStandby, 3, 5 * kMs), Verdict::kHold);
  EXPECT_EQ(rule.due_ns(), 7 * kMs);  // the owner is silent since the first one held
  EXPECT_TRUE(rule.Expire(7 * kMs));
  EXPECT_EQ(rule.last_switch().tick, 3u);
}

msg::JointCommand Command(std::uint64_t tick, std::uint32_t instance) {
  msg::JointCommand c;
  c.header().tick(tick);
  c.header().instance()[static_cast<std::size_t>(Stage::kActuation)] = instance;
  return c;
}

TEST(OwnerArbiter, HandsTheStandbysHeldSampleOverFromItsThreadWhenTheOwnerStaysSilent) {
  std::mutex mutex;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> got;
  std::atomic<int> switches{0};
  OwnerArbiter<msg::JointCommand> arbiter(
      Stage::kActuation, 2.0,
      [&](const msg::JointCommand& c, std::int64_t) {
        std::lock_guard<std::mutex> lock(mutex);
        got.emplace_back(c.header().tick(),
                         static_cast<std::uint32_t>(c.header().instance()[4]));
      },
      [&](const OwnerRule::Switch&) { ++switches; });
  arbiter.OnSample(Command(1, kPrimary), NowNs());  // held 2 ms: the first owner
  arbiter.OnSample(Command(1, kStandby), NowNs());  // weaker: dropped
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const auto held_at = std::chrono::steady_clock::now();
  arbiter.OnSample(Command(2, kStandby), NowNs());  // the primary never sends tick 2
  while (std::chrono::steady_clock::now() - held_at < std::chrono::seconds(2)) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (got.size() == 2) break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const double waited_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - held_at).count();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(got.size(), 2u) << "the held sample was never handed over";
  EXPECT_EQ(got[1], std::make_pair(std::uint64_t{2}, kStandby));
  EXPECT_GE(waited_ms, 2.0);
  EXPECT_EQ(switches.load(), 1);
  EXPECT_EQ(arbiter.switches(), 1u);
  EXPECT_EQ(arbiter.dropped(), 1u);
  std::printf("held tick handed over after %.2f ms (takeover 2 ms)\n", waited_ms);
}

TEST(OwnerArbiter, DeliversNothingAfterStop) {
  std::atomic<int> delivered{0};
  OwnerArbiter<msg::JointCommand> arbiter(Stage::kActuation, 1.0,
                                          [&](const msg::JointCommand&, std::int64_t) { ++delivered; });
  arbiter.OnSample(Command(1, kPrimary), NowNs());  // held 1 ms: the first owner
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  arbiter.OnSample(Command(2, kStandby), NowNs());  // held
  arbiter.Stop();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  arbiter.OnSample(Command(3, kPrimary), NowNs());
  EXPECT_EQ(delivered.load(), 1);
}

}  // namespace
}  // namespace stance::bus
