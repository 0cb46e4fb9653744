// OwnerRule and OwnerArbiter (owner_arbiter.hpp): a stage's input changes
// instance only when another instance sent a tick the owner did not send in
// time and kept silent after that tick was covered, or was late three times
// in a row; a late owner, a chain that stops, or the former owner coming back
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

TEST(OwnerRule, AnOwnerSilentAfterACoverLosesTheInputForGoodAtTheReleaseTime) {
  OwnerRule rule(3 * kMs);  // release: 10 takeover times, 30 ms
  EXPECT_EQ(rule.release_ns(), 30 * kMs);
  StartWith(rule, kPrimary, 1);
  rule.OnSample(kStandby, 1, 3 * kMs);
  // The primary dies: the standby's tick 2 is held for 3 ms, then taken as a
  // cover; the primary still owns the input.
  EXPECT_EQ(rule.OnSample(kStandby, 2, 4 * kMs), Verdict::kHold);
  EXPECT_FALSE(rule.Expire(7 * kMs - 1));
  EXPECT_TRUE(rule.Expire(7 * kMs));
  EXPECT_FALSE(rule.switched());
  EXPECT_TRUE(rule.cover_started());
  EXPECT_TRUE(rule.covering());
  EXPECT_EQ(rule.last_cover().owner, kPrimary);
  EXPECT_EQ(rule.last_cover().lender, kStandby);
  EXPECT_EQ(rule.last_cover().tick, 2u);
  EXPECT_EQ(rule.owner(), kPrimary);
  // While it covers, the standby's ticks are taken as they come, no wait.
  for (std::uint64_t tick = 3; tick <= 30; ++tick) {
    EXPECT_EQ(rule.OnSample(kStandby, tick, (5 + static_cast<std::int64_t>(tick)) * kMs),
              Verdict::kTake);
    EXPECT_FALSE(rule.switched());
  }
  // 30 ms after the cover began, without a sample of the primary: for good.
  EXPECT_EQ(rule.OnSample(kStandby, 31, 37 * kMs), Verdict::kTake);
  EXPECT_TRUE(rule.switched());
  EXPECT_EQ(rule.owner(), kStandby);
  EXPECT_EQ(rule.last_switch().from, kPrimary);
  EXPECT_EQ(rule.last_switch().tick, 31u);
  EXPECT_EQ(rule.last_switch().cover_tick, 2u);
  EXPECT_EQ(rule.last_switch().reason, OwnerRule::Switch::Reason::kSilent);
  EXPECT_EQ(rule.last_switch().silent_ns, 30 * kMs);  // from the cover's start at 7 ms
  EXPECT_TRUE(rule.IsDemoted(kPrimary));
  EXPECT_FALSE(rule.covering());
  // The frozen primary continued: its stale ticks and its later ticks are
  // not taken though it is stronger; the standby keeps the input.
  EXPECT_EQ(rule.OnSample(kPrimary, 2, 520 * kMs), Verdict::kDrop);
  EXPECT_EQ(rule.OnSample(kStandby, 32, 521 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.OnSample(kPrimary, 32, 521 * kMs), Verdict::kDrop);
  EXPECT_EQ(rule.switches(), 1u);
  EXPECT_EQ(rule.covers(), 1u);
  EXPECT_EQ(rule.covered_ticks(), 29u);  // ticks 2 to 30
}

TEST(OwnerRule, AnOwnerLateForOneTickHasItCoveredAndKeepsTheInput) {
  // The primary is kept off its core 5 ms (a busy machine, or a continued
  // process catching up beside it): its ticks 2 and 3 come from the standby,
  // its own late ones are dropped, and it sends tick 4 first again.
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 1);
  EXPECT_EQ(rule.OnSample(kStandby, 2, 4 * kMs), Verdict::kHold);
  EXPECT_TRUE(rule.Expire(7 * kMs));
  EXPECT_TRUE(rule.cover_started());
  EXPECT_EQ(rule.OnSample(kStandby, 3, 8 * kMs), Verdict::kTake);
  // Its own latest again (a re-send): the stage's RepeatFilter judges it.
  EXPECT_EQ(rule.OnSample(kPrimary, 1, 8 * kMs + 500'000), Verdict::kTake);
  EXPECT_FALSE(rule.covering());  // alive: the cover ends
  EXPECT_EQ(rule.OnSample(kPrimary, 2, 9 * kMs), Verdict::kDrop);  // covered already
  EXPECT_EQ(rule.OnSample(kPrimary, 3, 9 * kMs + 100'000), Verdict::kDrop);
  EXPECT_EQ(rule.OnSample(kPrimary, 4, 10 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.OnSample(kStandby, 4, 10 * kMs + 200'000), Verdict::kDrop);
  // Long after the release time the owner is still the primary.
  EXPECT_EQ(rule.OnSample(kStandby, 5, 100 * kMs), Verdict::kHold);
  EXPECT_EQ(rule.OnSample(kPrimary, 5, 101 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.owner(), kPrimary);
  EXPECT_EQ(rule.switches(), 0u);
  EXPECT_EQ(rule.covers(), 1u);
  EXPECT_EQ(rule.covered_ticks(), 2u);
  EXPECT_FALSE(rule.IsDemoted(kPrimary));
}

TEST(OwnerRule, AnOwnersNewTickSequenceIsTakenAndTheStandbyJudgedAgainstIt) {
  // The simulator restarted: its ticks begin again at 0, less than
  // TickGate's maximum jump below the last one (the stage's TickGate judges
  // the new sequence, not this rule).
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 500);
  for (std::uint64_t tick = 0; tick <= 5; ++tick) {
    EXPECT_EQ(rule.OnSample(kPrimary, tick, (4 + static_cast<std::int64_t>(tick)) * kMs),
              Verdict::kTake);
  }
  EXPECT_EQ(rule.OnSample(kStandby, 5, 10 * kMs), Verdict::kDrop);
  EXPECT_EQ(rule.OnSample(kStandby, 6, 10 * kMs), Verdict::kHold);
  EXPECT_EQ(rule.OnSample(kPrimary, 6, 11 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.due_ns(), OwnerRule::kNever);
  EXPECT_EQ(rule.covers(), 0u);
}

TEST(OwnerRule, AnOwnerLateThreeTimesInARowLosesTheInputThoughAlive) {
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 1);
  std::int64_t now = 10 * kMs;
  std::uint64_t tick = 2;
  // Late by 4 ms at every tick: covered, then its late sample ends the cover.
  const auto late_tick = [&] {
    EXPECT_EQ(rule.OnSample(kStandby, tick, now), Verdict::kHold);
    EXPECT_TRUE(rule.Expire(now + 3 * kMs));
    const bool switched = rule.switched();
    EXPECT_EQ(rule.OnSample(kPrimary, tick, now + 4 * kMs), Verdict::kDrop);
    now += 5 * kMs;
    ++tick;
    return switched;
  };
  EXPECT_FALSE(late_tick());
  EXPECT_FALSE(late_tick());
  EXPECT_EQ(rule.last_cover().in_a_row, 2);
  // One tick sent first in between starts the count again.
  EXPECT_EQ(rule.OnSample(kPrimary, tick, now), Verdict::kTake);
  EXPECT_EQ(rule.OnSample(kStandby, tick, now + 100'000), Verdict::kDrop);
  now += kMs;
  ++tick;
  EXPECT_FALSE(late_tick());
  EXPECT_FALSE(late_tick());
  EXPECT_EQ(rule.owner(), kPrimary);
  EXPECT_TRUE(late_tick());  // the third in a row
  EXPECT_EQ(rule.owner(), kStandby);
  EXPECT_EQ(rule.last_switch().reason, OwnerRule::Switch::Reason::kLateInARow);
  EXPECT_TRUE(rule.IsDemoted(kPrimary));
  EXPECT_EQ(rule.switches(), 1u);
  EXPECT_EQ(rule.covers(), 4u);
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
  EXPECT_EQ(rule.last_switch().reason, OwnerRule::Switch::Reason::kStronger);
  EXPECT_EQ(rule.owner(), 20u);
  // The swapped-in instance dies; the old one's output covers after 3 ms
  // and owns the input 30 ms later.
  EXPECT_EQ(rule.OnSample(kPrimary, 3, 5 * kMs), Verdict::kHold);
  EXPECT_TRUE(rule.Expire(8 * kMs));
  EXPECT_TRUE(rule.cover_started());
  EXPECT_EQ(rule.owner(), 20u);
  EXPECT_EQ(rule.OnSample(kPrimary, 4, 38 * kMs), Verdict::kTake);
  EXPECT_TRUE(rule.switched());
  EXPECT_EQ(rule.owner(), kPrimary);
  EXPECT_TRUE(rule.IsDemoted(20));
  // Back (after a stall): stronger but demoted, so only by the same rule.
  EXPECT_EQ(rule.OnSample(20, 5, 39 * kMs), Verdict::kHold);
  EXPECT_EQ(rule.OnSample(kPrimary, 5, 40 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.owner(), kPrimary);
}

TEST(OwnerRule, AnOwnersFarFutureTickDoesNotShutTheOthersOut) {
  // A rogue owner's last sample had tick 10^12; the real producer's ticks
  // are far below: another sequence, taken over after the takeover time.
  OwnerRule rule(3 * kMs);
  StartWith(rule, kPrimary, 500);
  EXPECT_EQ(rule.OnSample(1'000'000, 1'000'000'000'000ULL, 4 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.OnSample(kPrimary, 501, 5 * kMs), Verdict::kHold);
  EXPECT_TRUE(rule.Expire(8 * kMs));  // covered, then owned at the release time
  EXPECT_EQ(rule.OnSample(kPrimary, 502, 9 * kMs), Verdict::kTake);
  EXPECT_EQ(rule.OnSample(kPrimary, 532, 38 * kMs), Verdict::kTake);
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
  EXPECT_EQ(rule.last_cover().tick, 3u);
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
  std::atomic<int> switches{0}, covers{0};
  OwnerArbiter<msg::JointCommand> arbiter(
      Stage::kActuation, 2.0,
      [&](const msg::JointCommand& c, std::int64_t) {
        std::lock_guard<std::mutex> lock(mutex);
        got.emplace_back(c.header().tick(),
                         static_cast<std::uint32_t>(c.header().instance()[4]));
      },
      [&](const OwnerRule::Switch&) { ++switches; }, [&](const OwnerRule::Cover&) { ++covers; },
      20.0);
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
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_EQ(got.size(), 2u) << "the held sample was never handed over";
    EXPECT_EQ(got[1], std::make_pair(std::uint64_t{2}, kStandby));
  }
  EXPECT_GE(waited_ms, 2.0);
  EXPECT_EQ(covers.load(), 1);  // a cover: the primary still owns the input
  EXPECT_EQ(switches.load(), 0);
  std::printf("held tick handed over after %.2f ms (takeover 2 ms)\n", waited_ms);
  // The standby's next tick after the release time (20 ms): the input is its.
  std::this_thread::sleep_for(std::chrono::milliseconds(25));
  arbiter.OnSample(Command(3, kStandby), NowNs());
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2], std::make_pair(std::uint64_t{3}, kStandby));
  EXPECT_EQ(switches.load(), 1);
  EXPECT_EQ(arbiter.switches(), 1u);
  EXPECT_EQ(arbiter.covers(), 1u);
  EXPECT_EQ(arbiter.dropped(), 1u);
}

TEST(OwnerArbiter, DeliversNothingAfterStop) {
  // A takeover time of 10 s, so that nothing held is due before Stop() even
  // when this thread is kept off its core (1 ms failed so in a CI run).
  std::atomic<int> delivered{0};
  OwnerArbiter<msg::JointCommand> arbiter(Stage::kActuation, 10'000.0,
                                          [&](const msg::JointCommand&, std::int64_t) { ++delivered; });
  arbiter.OnSample(Command(1, kPrimary), NowNs());  // held
  arbiter.OnSample(Command(2, kPrimary), NowNs());  // its next sample: the first owner, taken
  arbiter.OnSample(Command(3, kStandby), NowNs());  // held
  arbiter.Stop();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  arbiter.OnSample(Command(4, kPrimary), NowNs());
  EXPECT_EQ(delivered.load(), 1);
}

}  // namespace
}  // namespace stance::bus
