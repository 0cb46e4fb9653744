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
