// TickJoin (tick_join.hpp): a stage's inputs paired by tick, without DDS or
// clocks. Phase II's join (two leading slots: problem, Phase I solution) and
// actuation's (a leading state, two following solutions).
#include "stance/bus/tick_join.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "stance/core/allocation_counter.hpp"

namespace stance::bus {
namespace {

using Verdict = TickGate::Verdict;
constexpr std::size_t kProblem = 0, kSolution = 1;

/// An input as a stage gives it: admitted, then put when taken.
template <std::size_t N>
struct Feed {
  TickJoin<N>& join;
  int stale = 0, jumps = 0, unpaired = 0;
  bool operator()(std::size_t slot, std::uint64_t tick, std::int64_t taken_ns = 0) {
    switch (join.Admit(slot, tick)) {
      case Verdict::kStale:
        ++stale;
        return false;
      case Verdict::kJump:
        ++jumps;
        return false;
      case Verdict::kTake:
        break;
    }
    unpaired += join.Put(slot, tick, taken_ns).count();
    return true;
  }
};

TEST(TickJoin, InOrderEachTickIsCompleteOnceBothSlotsHoldIt) {
  TickJoin<2> join;
  Feed<2> feed{join};
  for (std::uint64_t k = 0; k < 5; ++k) {
    ASSERT_TRUE(feed(kProblem, k, 100 * k));
    EXPECT_FALSE(join.Complete()) << k;
    ASSERT_TRUE(feed(kSolution, k, 100 * k + 40));
    ASSERT_TRUE(join.Complete()) << k;
    EXPECT_EQ(join.tick(), k);
    EXPECT_EQ(join.LatestTaken(), static_cast<std::int64_t>(100 * k + 40));
    join.Consume();
    EXPECT_FALSE(join.Complete());
    EXPECT_FALSE(join.Holds(kProblem));
    EXPECT_FALSE(join.Holds(kSolution));
  }
  EXPECT_EQ(feed.stale, 0);
  EXPECT_EQ(feed.unpaired, 0);
}

TEST(TickJoin, OutOfOrderTheSolutionMayComeFirstAndTheLatestArrivalIsTheStart) {
  TickJoin<2> join;
  Feed<2> feed{join};
  ASSERT_TRUE(feed(kSolution, 7, 500));
  EXPECT_FALSE(join.Complete());
  ASSERT_TRUE(feed(kProblem, 7, 300));  // taken earlier on its reader, handed over later
  ASSERT_TRUE(join.Complete());
  EXPECT_EQ(join.LatestTaken(), 500);
  join.Consume();
  // Tick 8's problem, then tick 8's solution: in order again.
  ASSERT_TRUE(feed(kProblem, 8, 900));
  ASSERT_TRUE(feed(kSolution, 8, 950));
  EXPECT_TRUE(join.Complete());
  EXPECT_EQ(feed.unpaired, 0);
}

TEST(TickJoin, AnInputOfAnOlderTickThanTheNewestOnEitherSlotIsStale) {
  TickJoin<2> join;
  Feed<2> feed{join};
  ASSERT_TRUE(feed(kProblem, 10));
  EXPECT_FALSE(feed(kSolution, 9));  // older than the problem just taken
  EXPECT_EQ(feed.stale, 1);
  EXPECT_TRUE(join.Holds(kProblem, 10)) << "a stale input changes nothing held";
  EXPECT_FALSE(join.Holds(kSolution));
}

TEST(TickJoin, OneSideSkippingATickLeavesTheOtherSidesInputUnpaired) {
  // Phase I's solution of tick 3 never comes: the problem of 3 is overtaken
  // by the solution of 4 (counted once), and tick 4 pairs.
  TickJoin<2> join;
  Feed<2> feed{join};
  ASSERT_TRUE(feed(kProblem, 2));
  ASSERT_TRUE(feed(kSolution, 2));
  join.Consume();
  ASSERT_TRUE(feed(kProblem, 3));
  ASSERT_TRUE(feed(kSolution, 4));
  EXPECT_EQ(feed.unpaired, 1);
  EXPECT_FALSE(join.Holds(kProblem)) << "the overtaken problem is dropped";
  ASSERT_TRUE(feed(kProblem, 4));
  EXPECT_TRUE(join.Complete());
  EXPECT_EQ(feed.unpaired, 1);
}

TEST(TickJoin, AnInputReplacedOnItsOwnSlotBeforePairingIsUnpaired) {
  TickJoin<2> join;
  TickJoin<2>::Unpaired u = join.Put(kProblem, 5, 0);
  EXPECT_EQ(u.count(), 0);
  u = join.Put(kProblem, 6, 0);  // problem 5's solution never came
  EXPECT_TRUE(u.replaced);
  EXPECT_EQ(u.replaced_tick, 5u);
  EXPECT_EQ(u.overtaken, 0);
  EXPECT_EQ(u.count(), 1);
  // An older solution held is overtaken by the problem's newer tick.
  TickJoin<2> other;
  other.Put(kSolution, 4, 0);
  u = other.Put(kProblem, 6, 0);
  EXPECT_FALSE(u.replaced);
  EXPECT_EQ(u.overtaken, 1);
  EXPECT_FALSE(other.Holds(kSolution));
}

TEST(TickJoin, TheSameTickAgainIsHeldOnceAndPairedAgainAfterItsOutput) {
  // The simulator's start-up repeat of tick 0 reaches Phase II as a new
  // problem and solution of tick 0 (fresh stamps): solved again. A re-send
  // of the same sample is the stage's RepeatFilter's to drop, before Put.
  TickJoin<2> join;
  Feed<2> feed{join};
  ASSERT_TRUE(feed(kProblem, 0, 10));
  ASSERT_TRUE(feed(kProblem, 0, 20));  // again before pairing: replaces nothing
  EXPECT_EQ(feed.unpaired, 0);
  EXPECT_EQ(join.taken_ns(kProblem), 20);
  ASSERT_TRUE(feed(kSolution, 0, 30));
  ASSERT_TRUE(join.Complete());
  join.Consume();
  EXPECT_TRUE(join.consumed());
  ASSERT_TRUE(feed(kProblem, 0, 40)) << "a leader's tick again is admitted after the output";
  EXPECT_FALSE(join.consumed());
  ASSERT_TRUE(feed(kSolution, 0, 50));
  EXPECT_TRUE(join.Complete());
  EXPECT_EQ(feed.stale + feed.unpaired, 0);
}

TEST(TickJoin, AFarAheadTickIsAJumpAndTheRealTicksGoOn) {
  TickJoin<2> join;
  Feed<2> feed{join};
  for (std::uint64_t k = 0; k < 20; ++k) {
    ASSERT_TRUE(feed(kProblem, k));
    ASSERT_TRUE(feed(kSolution, k));
    join.Consume();
  }
  EXPECT_FALSE(feed(kSolution, 1000000000000ull));  // a stray sample
  EXPECT_EQ(feed.jumps, 1);
  EXPECT_EQ(join.gate().last(), 19u) << "the gate did not move";
  ASSERT_TRUE(feed(kProblem, 20));
  ASSERT_TRUE(feed(kSolution, 20));
  EXPECT_TRUE(join.Complete());
  EXPECT_EQ(feed.stale + feed.unpaired, 0);
}

TEST(TickJoin, ARestartedTickSequenceIsFollowedAfterTheGatesResync) {
  TickJoin<2> join(TickJoin<2>::kAllSlots, 1000, 4);
  Feed<2> feed{join};
  for (std::uint64_t k = 5000; k < 5010; ++k) {
    feed(kProblem, k);
    feed(kSolution, k);
    join.Consume();
  }
  // The simulator restarted at 0: refused (stale) until the gate follows it.
  EXPECT_FALSE(feed(kProblem, 0));
  EXPECT_FALSE(feed(kSolution, 0));
  EXPECT_FALSE(feed(kProblem, 1));
  EXPECT_FALSE(join.resynchronized());
  ASSERT_TRUE(feed(kSolution, 1));
  EXPECT_TRUE(join.resynchronized());
  EXPECT_EQ(join.tick(), 1u);
  ASSERT_TRUE(feed(kProblem, 1));
  EXPECT_TRUE(join.Complete());
  EXPECT_EQ(feed.stale, 3);
}

TEST(TickJoin, TicksNearTheTopOfUint64PairWithoutWrapping) {
  // Ticks are uint64: nothing wraps; the largest ticks pair as any other,
  // and tick 0 after them is stale (older), not a tick ahead.
  constexpr std::uint64_t kTop = std::numeric_limits<std::uint64_t>::max();
  TickJoin<2> join;
  Feed<2> feed{join};
  for (std::uint64_t k = kTop - 3; k != 0; ++k) {  // kTop - 3 ... kTop, then stops at 0
    ASSERT_TRUE(feed(kProblem, k)) << k;
    ASSERT_TRUE(feed(kSolution, k)) << k;
    ASSERT_TRUE(join.Complete()) << k;
    join.Consume();
  }
  EXPECT_EQ(join.tick(), kTop);
  EXPECT_FALSE(feed(kProblem, 0));
  EXPECT_EQ(feed.stale, 1);
  EXPECT_EQ(feed.jumps, 0);
  // A held kTop - 1 is overtaken by kTop, not taken for newer.
  TickJoin<2> other;
  other.Put(kSolution, kTop - 1, 0);
  EXPECT_EQ(other.Put(kProblem, kTop, 0).overtaken, 1);
}

// Actuation: the state (slot 0) leads, Phase I's and Phase II's solutions follow.
constexpr std::size_t kState = 0, kPhase1 = 1, kPhase2 = 2;
constexpr std::uint32_t kStateLeads = 1u << kState;

TEST(TickJoin, FollowersPairWithTheLeadersTickAndAreStaleAfterItsOutput) {
  TickJoin<3> join(kStateLeads);
  Feed<3> feed{join};
  ASSERT_TRUE(feed(kState, 4, 1000));
  ASSERT_TRUE(feed(kPhase1, 4, 1200));
  EXPECT_TRUE(join.Holds(kPhase1, join.tick()));
  EXPECT_FALSE(join.Complete());
  ASSERT_TRUE(feed(kPhase2, 4, 1300));
  EXPECT_TRUE(join.Complete());
  EXPECT_EQ(join.taken_ns(kState), 1000);
  join.Consume();  // the command of tick 4 went out
  EXPECT_FALSE(feed(kPhase2, 4)) << "after its command: stale";
  EXPECT_FALSE(feed(kPhase1, 3)) << "older than the state";
  EXPECT_EQ(feed.stale, 2);
  EXPECT_EQ(join.Admit(kState, 4), Verdict::kTake) << "the state again: the stage re-sends";
  EXPECT_TRUE(join.consumed());
}

TEST(TickJoin, ReopenedFollowersOfAConsumedTickAreHeldForItsLeaderAgain) {
  // Actuation's safe command for tick 0 went out without any solution; the
  // chain's answer to the simulator's re-send of state 0 comes before the
  // re-sent state: held, and paired with it.
  TickJoin<3> join(kStateLeads);
  Feed<3> feed{join};
  ASSERT_TRUE(feed(kState, 0, 1000));
  join.Consume();
  join.ReopenFollowers();
  EXPECT_TRUE(join.consumed());
  ASSERT_TRUE(feed(kPhase1, 0, 2000));
  ASSERT_TRUE(feed(kPhase2, 0, 2100));
  EXPECT_FALSE(join.Complete()) << "consumed: not before its state comes again";
  ASSERT_TRUE(feed(kState, 0, 2200));
  EXPECT_TRUE(join.Complete());
  EXPECT_EQ(join.LatestTaken(), 2200);
  EXPECT_EQ(feed.stale, 0);
  // Consumed again (not reopened): a follower of it is stale, as usual.
  join.Consume();
  EXPECT_FALSE(feed(kPhase2, 0));
  // Reopening needs a consumed tick, and a leader's input closes it.
  TickJoin<3> open(kStateLeads);
  Feed<3> other{open};
  ASSERT_TRUE(other(kState, 5));
  open.ReopenFollowers();  // not consumed: nothing to reopen
  open.Consume();
  EXPECT_FALSE(other(kPhase1, 5));
  open.ReopenFollowers();
  ASSERT_TRUE(other(kState, 5));
  open.Consume();
  EXPECT_FALSE(other(kPhase1, 5)) << "the leader's input put since closed it";
}

TEST(TickJoin, AFollowerMayComeBeforeItsLeaderOrAheadOfItsTick) {
  TickJoin<3> join(kStateLeads);
  Feed<3> feed{join};
  ASSERT_TRUE(feed(kPhase1, 0)) << "no state yet: taken";
  ASSERT_TRUE(feed(kState, 0));
  EXPECT_TRUE(join.Holds(kPhase1, 0));
  // Tick 1's solution before the command of tick 0 went out: held, ahead.
  ASSERT_TRUE(feed(kPhase2, 1));
  join.Consume();
  EXPECT_TRUE(join.Holds(kPhase2, 1)) << "only the inputs of the consumed tick are emptied";
  ASSERT_TRUE(feed(kState, 1));
  EXPECT_TRUE(join.Holds(kPhase2, join.tick()));
  EXPECT_EQ(feed.unpaired, 0);
}

TEST(TickJoin, ALeaderMovingOnOvertakesOlderFollowersAndReplacesItsUnansweredTick) {
  // The state of tick 8 before the command of 7 went out: 7 is replaced
  // (actuation counts it as skipped) and the Phase I solution of 7 is
  // dropped; a follower is never gated (no jump), only stale.
  TickJoin<3> join(kStateLeads);
  ASSERT_EQ(join.Put(kState, 7, 0).count(), 0);
  ASSERT_EQ(join.Put(kPhase1, 7, 0).count(), 0);
  const TickJoin<3>::Unpaired u = join.Put(kState, 8, 0);
  EXPECT_TRUE(u.replaced);
  EXPECT_EQ(u.replaced_tick, 7u);
  EXPECT_EQ(u.overtaken, 1);
  EXPECT_FALSE(join.Holds(kPhase1));
  EXPECT_EQ(join.Admit(kPhase1, 8 + 5000), Verdict::kTake);
  // A follower's input of another tick replaces its slot's but leaves the
  // leader's tick alone.
  EXPECT_FALSE(join.Put(kPhase1, 9, 0).replaced);  // its slot was empty
  EXPECT_TRUE(join.Put(kPhase1, 8, 0).replaced);
  EXPECT_EQ(join.tick(), 8u);
  join.Drop(kPhase1);
  EXPECT_FALSE(join.Holds(kPhase1));
}

TEST(TickJoin, NoAllocation) {
  TickJoin<3> join(kStateLeads);
  CountAllocations count;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    join.Admit(kState, k);
    join.Put(kState, k, 0);
    join.Admit(kPhase1, k);
    join.Put(kPhase1, k, 0);
    join.Consume();
  }
  EXPECT_EQ(count.count(), 0u);
}

}  // namespace
}  // namespace stance::bus
