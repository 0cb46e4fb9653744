// The Republisher's watch of its own topic (--republish-on-release) over
// real Fast DDS in one process, with DDS's exclusive ownership and a 3.5 ms
// deadline (tests/bus/data/exclusive_deadline.xml, stance's failover QoS
// before OwnerArbiter): the watch needs a deadline to see a release. A
// binary of its own: one profiles file per process. (That QoS's handover
// itself flapped on a busy host, 107 of 200 standby samples through while
// the primary wrote every millisecond; owner_arbiter_dds_test.cpp tests the
// failover QoS in use now.)
#include <gtest/gtest.h>

#include <cstdio>
#include <mutex>

#include "stance/bus/node.hpp"

#include "bus_test_support.hpp"
#include "clean_shm.hpp"
#include "test_domain.hpp"

namespace stance::bus {
namespace {

const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);
const std::string kFailoverQos = STANCE_SOURCE_DIR "/tests/bus/data/exclusive_deadline.xml";

}  // namespace

namespace testing {
const int kTestDomain = stance::testing::TestDomain(32);  // STANCE_TEST_DOMAIN_BASE shifts it
}  // namespace testing

namespace {
using testing::Options;

// A primary (strength 20) and a standby (strength 10) of one stage, a
// downstream reader, and the standby's Republisher with a watch of the topic
// and no timed re-send. `ticks_from_standby` counts what the reader took from
// the standby; `standby_taken_ns` is when it last did (CLOCK_MONOTONIC ns).
// `taken` and `dropped` count the samples a stage would take and drop
// (RepeatFilter).
struct WatchRig {
  WatchRig()
      : primary_bus(Options("primary", kFailoverQos)),
        standby_bus(Options("standby", kFailoverQos)),
        sub(Options("downstream", kFailoverQos)) {
    reader = sub.MakeReader<msg::JointCommand>([this](const msg::JointCommand& c, std::int64_t t) {
      {
        std::lock_guard<std::mutex> lock(filter_mutex);
        ++(filter.IsRepeat(c.header()) ? dropped : taken);
      }
      if (c.header().instance()[4] != 10) {
        primary_tick = c.header().tick();
        return;
      }
      standby_tick = c.header().tick();
      standby_taken_ns = t;
      ++ticks_from_standby;
    });
    primary = primary_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 20);
    standby = standby_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 10);
    NodeOptions options;
    options.strength = 10;
    options.republish_on_release = true;
    again = std::make_unique<Republisher<msg::JointCommand>>(
        standby_bus, standby, TopicOf<msg::JointCommand>::kDefaultTopic, Stage::kActuation, options);
  }
  bool Matched() {
    // Both writers are matched by the downstream reader and the standby's
    // watch. The writers' counts alone could include readers of the test
    // before, whose participants are not gone from discovery yet.
    return testing::WaitFor(
        [&] {
          return primary.matched() >= 2 && standby.matched() >= 2 &&
                 reader.counters().matched_writers.load() >= 2;
        },
        10.0);
  }
  /// The primary writes ticks 1..last, 1 ms apart, and the downstream reader
  /// and the watch have taken the last one: the primary owns the topic there.
  bool PrimaryOwns(std::uint64_t last) {
    for (std::uint64_t k = 1; k <= last; ++k) {
      primary_last_write_ns = NowNs();
      if (!primary.Write(Command(k, 20))) return false;
      if (k < last) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return testing::WaitFor(
        [&] {
          return primary_tick.load() == last && again->latest_tick_seen() == last;
        },
        1.0);
  }
  msg::JointCommand Command(std::uint64_t tick, std::uint32_t instance) {
    msg::JointCommand c;
    BeginTick(c.header(), tick, 0.0);
    c.header().instance()[4] = instance;
    StampPublished(c.header(), Stage::kActuation);
    return c;
  }
  Bus primary_bus, standby_bus, sub;
  Reader<msg::JointCommand> reader;
  Writer<msg::JointCommand> primary, standby;
  std::unique_ptr<Republisher<msg::JointCommand>> again;
  std::mutex filter_mutex;
  RepeatFilter filter{Stage::kActuation};
  std::atomic<int> ticks_from_standby{0}, taken{0}, dropped{0};
  std::atomic<std::uint64_t> primary_tick{0}, standby_tick{0};
  std::atomic<std::int64_t> standby_taken_ns{0};
  std::int64_t primary_last_write_ns = 0;
};

// The primary dies after tick 3; the standby's tick 4 was dropped (the
// primary still owned the topic), and nothing else comes (a lockstep set
// waits for that tick). With the watch the standby re-sends tick 4 when the
// readers release the silent primary, a few ms later. (Without a re-send
// tick 4 would never arrive.)
TEST(Republisher, WithAWatchResendsTheStandbysTickTheDeadOwnerNeverSentOnceTheReadersReleaseIt) {
  WatchRig rig;
  ASSERT_TRUE(rig.again->watching());
  ASSERT_TRUE(rig.Matched());
  ASSERT_TRUE(rig.PrimaryOwns(3));
  const msg::JointCommand pending = rig.Command(4, 10);
  ASSERT_TRUE(rig.standby.Write(pending));  // dropped: the primary owns the topic
  rig.again->Sent(pending);
  // Fast DDS's deadline and liveliness timers fire about 3 ms after the last
  // sample (it arms them in whole ms), now and then over 100 ms late.
  testing::WaitFor([&] { return rig.ticks_from_standby.load() > 0; }, 2.0);
  // Taken once or more: this reader keeps no RepeatFilter (a stage drops the
  // re-sends after the first as repeats).
  ASSERT_GE(rig.ticks_from_standby.load(), 1)
      << "the standby's pending tick never arrived: re-sent " << rig.again->count()
      << ", on a release " << rig.again->released_count() << ", the owner's latest tick "
      << rig.again->latest_tick_seen() << ", downstream deadlines missed "
      << rig.reader.counters().deadline_missed.load() << ", liveliness lost "
      << rig.reader.counters().liveliness_lost.load();
  EXPECT_EQ(rig.standby_tick.load(), 4u);
  EXPECT_GE(rig.again->released_count(), 1u);
  EXPECT_EQ(rig.again->latest_tick_seen(), 3u) << "the watch counted the standby's own samples";
  const double after_ms =
      1e-6 * static_cast<double>(rig.standby_taken_ns.load() - rig.primary_last_write_ns);
  std::printf("the standby's tick 4 taken %.2f ms after the primary's last write\n", after_ms);
  EXPECT_GT(after_ms, 2.0) << "taken before the readers could have released the primary";
  // At most kMaxReleaseResends, then nothing until a new Sent().
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_LE(rig.again->released_count(),
            static_cast<std::uint64_t>(Republisher<msg::JointCommand>::kMaxReleaseResends));
}

// A gap, not a death, or a primary that died after its tick 3 reached the
// watch: both instances sent tick 3 and then went quiet. The readers release
// the primary and the standby re-sends tick 3, since a downstream reader
// may not have got the primary's (it sends to its readers one after the
// other): twice (0.5 and 1.5 ms after the release), however many releases
// follow. A reader that took the primary's tick 3 drops it (RepeatFilter),
// so tick 3 is taken once.
TEST(Republisher, WithAWatchResendsTheOwnersLastTickOnAReleaseAndAReaderThatTookItDropsIt) {
  WatchRig rig;
  ASSERT_TRUE(rig.Matched());
  ASSERT_TRUE(rig.PrimaryOwns(3));
  const int taken_before = rig.taken.load();
  const msg::JointCommand pending = rig.Command(3, 10);
  ASSERT_TRUE(rig.standby.Write(pending));  // dropped: the primary owns the topic
  rig.again->Sent(pending);
  testing::WaitFor([&] { return rig.dropped.load() > 0; }, 2.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the retries
  EXPECT_GE(rig.reader.counters().deadline_missed.load(), 1u) << "no release happened";
  EXPECT_EQ(rig.again->released_count(),
            static_cast<std::uint64_t>(Republisher<msg::JointCommand>::kMaxReleaseResends - 1))
      << "tick 3 was not re-sent twice on the releases";
  EXPECT_GE(rig.dropped.load(), 1) << "no re-send reached the reader";
  EXPECT_EQ(rig.taken.load(), taken_before) << "tick 3 taken again from the standby";
  EXPECT_EQ(rig.primary_tick.load(), 3u);
}

// The standby took over after a release and goes on with ticks 5, 6, ...
// (1 ms apart, so the topic stays alive and no reader misses a deadline).
// Each new output voids the retries asked for the one before: they are not
// re-sent. (A retry that outlived its output used to start the next output's
// re-sends with no release at all, and so on for every tick after.)
TEST(Republisher, WithAWatchANewOutputVoidsTheRetriesOfTheOneBefore) {
  WatchRig rig;
  ASSERT_TRUE(rig.Matched());
  ASSERT_TRUE(rig.PrimaryOwns(3));
  const msg::JointCommand pending = rig.Command(4, 10);
  ASSERT_TRUE(rig.standby.Write(pending));  // dropped: the primary owns the topic
  rig.again->Sent(pending);
  ASSERT_TRUE(testing::WaitFor([&] { return rig.again->released_count() >= 1; }, 2.0))
      << "no re-send on the release";
  const std::uint64_t missed_before = rig.reader.counters().deadline_missed.load();
  constexpr int kTicks = 30;
  for (std::uint64_t k = 5; k < 5 + kTicks; ++k) {
    const msg::JointCommand next = rig.Command(k, 10);
    ASSERT_TRUE(rig.standby.Write(next));
    rig.again->Sent(next);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const std::uint64_t missed = rig.reader.counters().deadline_missed.load() - missed_before;
  std::printf("re-sent on a release: %llu; deadlines missed while the standby wrote: %llu\n",
              static_cast<unsigned long long>(rig.again->released_count()),
              static_cast<unsigned long long>(missed));
  // The owner's death is two releases (its missed deadline, then its lost
  // liveliness; the second can come after tick 5 voided tick 4's retries),
  // each with up to 3 re-sends, and so is each deadline a hiccup of this
  // host may make the standby miss; not re-sends on every tick.
  const auto bound =
      2 * static_cast<std::uint64_t>(Republisher<msg::JointCommand>::kMaxReleaseResends) *
      (1 + missed);
  EXPECT_LE(rig.again->released_count(), bound);
  EXPECT_EQ(rig.standby_tick.load(), 4u + kTicks) << "the standby's outputs did not get through";
}

// The standby is behind: its pending tick is older than the owner's last.
// A re-send would be stale downstream, so there is none.
TEST(Republisher, WithAWatchStaysSilentWhenItsPendingTickIsOlderThanTheOwnersLast) {
  WatchRig rig;
  ASSERT_TRUE(rig.Matched());
  ASSERT_TRUE(rig.PrimaryOwns(3));
  const msg::JointCommand pending = rig.Command(2, 10);
  rig.again->Sent(pending);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // several deadlines
  EXPECT_GE(rig.reader.counters().deadline_missed.load(), 1u) << "no release happened";
  EXPECT_EQ(rig.again->released_count(), 0u);
  EXPECT_EQ(rig.again->count(), 0u);
}

}  // namespace
}  // namespace stance::bus
