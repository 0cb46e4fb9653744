// The failover QoS (deploy/qos/stance_failover.xml: SHARED ownership) with a
// stage input (MakeStageInput: OwnerArbiter) over real Fast DDS in one
// process: a primary (strength 20) and a standby (10) write every tick; the
// input takes the primary's, through gaps of the whole chain; when the
// primary stops, the standby's tick in flight is taken after the takeover
// time (20 ms here), the standby owns the input 10 takeover times later, and
// the primary, resumed after that, does not get the input back.
#include <gtest/gtest.h>

#include <cstdio>
#include <mutex>

#include "stance/bus/node.hpp"

#include "bus_test_support.hpp"
#include "clean_shm.hpp"

namespace stance::bus {
namespace {
const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);
const std::string kFailoverQos = STANCE_SOURCE_DIR "/deploy/qos/stance_failover.xml";
}  // namespace

namespace testing {
const int kTestDomain = 33;
}  // namespace testing

namespace {
using testing::Options;

constexpr std::uint32_t kPrimary = 20, kStandby = 10;
constexpr double kTakeoverMs = 20.0;

struct ArbitratedRig {
  ArbitratedRig()
      : primary_bus(Options("primary", kFailoverQos)),
        standby_bus(Options("standby", kFailoverQos)),
        sub(Options("stage", kFailoverQos)) {
    NodeOptions options;
    // 20 ms, not the nodes' 3: this test process is not real-time, and on a
    // loaded 2-core host (load 20) a sample written right after another one
    // by the same thread arrived more than 3 ms after it. Still shorter than
    // the chain's 30 ms gaps below.
    options.takeover_ms = kTakeoverMs;
    input = MakeStageInput<msg::JointCommand>(
        sub,
        [this](const msg::JointCommand& c, std::int64_t taken_ns) {
          std::lock_guard<std::mutex> lock(mutex);
          const auto instance = static_cast<std::uint32_t>(c.header().instance()[4]);
          if (any && instance != last_instance) ++switches;
          any = true;
          last_instance = instance;
          last_tick = c.header().tick();
          last_taken_ns = taken_ns;
          ++(instance == kPrimary ? from_primary : from_standby);
        },
        TopicOf<msg::JointCommand>::kDefaultTopic, Stage::kActuation, options);
    primary = primary_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic,
                                                        static_cast<int>(kPrimary));
    standby = standby_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic,
                                                        static_cast<int>(kStandby));
  }
  static msg::JointCommand Command(std::uint64_t tick, std::uint32_t instance) {
    msg::JointCommand c;
    BeginTick(c.header(), tick, 0.0);
    c.header().instance()[4] = instance;
    StampPublished(c.header(), Stage::kActuation);
    return c;
  }
  /// Both ways: the reader's match can come before the writers' (a writer
  /// that has not matched the reader yet drops the sample: VOLATILE).
  bool Matched() {
    return testing::WaitFor(
        [&] {
          return input.counters().matched_writers.load() >= 2 && primary.matched() >= 1 &&
                 standby.matched() >= 1;
        },
        10.0);
  }
  int Count(std::uint32_t instance) {
    std::lock_guard<std::mutex> lock(mutex);
    return instance == kPrimary ? from_primary : from_standby;
  }
  std::uint64_t Tick() {
    std::lock_guard<std::mutex> lock(mutex);
    return last_tick;
  }

  Bus primary_bus, standby_bus, sub;
  Reader<msg::JointCommand> input;
  Writer<msg::JointCommand> primary, standby;
  std::mutex mutex;
  bool any = false;
  std::uint32_t last_instance = 0;
  std::uint64_t last_tick = 0;
  std::int64_t last_taken_ns = 0;
  int switches = 0, from_primary = 0, from_standby = 0;
};

TEST(StageInput, WithTheFailoverQosTakesThePrimaryThroughChainGapsAndTheStandbyForGoodWhenItStops) {
  ArbitratedRig rig;
  ASSERT_TRUE(rig.Matched());
  // Start-up: both send tick 0 (again every 5 ms, as the simulator repeats
  // tick 0 until the chain answers); the primary owns the input from then on.
  ASSERT_TRUE(testing::WaitFor(
      [&] {
        rig.standby.Write(rig.Command(0, kStandby));
        rig.primary.Write(rig.Command(0, kPrimary));
        return testing::WaitFor([&] { return rig.Count(kPrimary) >= 1; }, 0.005);
      },
      2.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(2 * static_cast<int>(kTakeoverMs)));
  {
    // Counted from here (OwnerRule's tests cover the start-up itself).
    std::lock_guard<std::mutex> lock(rig.mutex);
    EXPECT_EQ(rig.last_instance, kPrimary);
    rig.from_primary = rig.from_standby = rig.switches = 0;
  }
  // Both instances answer every tick, the standby first every other tick;
  // every 25th tick the whole chain is silent for 30 ms (a late simulator
  // on a busy host: with DDS's deadline this released the owner).
  std::uint64_t tick = 1;
  for (; tick <= 200; ++tick) {
    const bool standby_first = tick % 2 == 0;
    if (standby_first) {
      ASSERT_TRUE(rig.standby.Write(rig.Command(tick, kStandby)));
    }
    ASSERT_TRUE(rig.primary.Write(rig.Command(tick, kPrimary)));
    if (!standby_first) {
      ASSERT_TRUE(rig.standby.Write(rig.Command(tick, kStandby)));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(tick % 25 == 0 ? 30 : 1));
  }
  ASSERT_TRUE(testing::WaitFor([&] { return rig.Tick() == 200; }, 2.0));
  {
    std::lock_guard<std::mutex> lock(rig.mutex);
    EXPECT_EQ(rig.from_primary, 200) << "DDS samples " << rig.input.counters().samples.load()
                                     << " (of 400 written), lost "
                                     << rig.input.counters().lost.load();
    EXPECT_EQ(rig.from_standby, 0);
    EXPECT_EQ(rig.switches, 0) << "the input changed instance without a failure";
  }
  // The primary stops (killed, or frozen by SIGSTOP) before tick 201; the
  // standby's tick 201 is all that comes (a lockstep chain waits for it).
  const std::int64_t sent_ns = NowNs();
  ASSERT_TRUE(rig.standby.Write(rig.Command(tick, kStandby)));
  ASSERT_TRUE(testing::WaitFor([&] { return rig.Tick() == 201; }, 2.0))
      << "the standby's tick in flight was never taken";
  double takeover_ms = 0;
  {
    std::lock_guard<std::mutex> lock(rig.mutex);
    takeover_ms = 1e-6 * static_cast<double>(rig.last_taken_ns - sent_ns);
    EXPECT_EQ(rig.last_instance, kStandby);
  }
  std::printf("standby's tick taken %.2f ms after it was sent (takeover %.0f ms)\n", takeover_ms,
              kTakeoverMs);
  EXPECT_GE(takeover_ms, kTakeoverMs);
  EXPECT_LT(takeover_ms, kTakeoverMs + 100.0);
  // The primary still frozen, the standby alone for ticks 202..500 (at
  // least 300 ms): it covers, then owns the input from the release time (10
  // takeover times, 200 ms, after the cover began) on.
  for (++tick; tick <= 500; ++tick) {
    ASSERT_TRUE(rig.standby.Write(rig.Command(tick, kStandby)));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(testing::WaitFor([&] { return rig.Tick() == 500; }, 2.0));
  // The primary resumes: its stale tick 201, then both write ticks 501..550,
  // the primary first: the standby keeps the input.
  ASSERT_TRUE(rig.primary.Write(rig.Command(201, kPrimary)));
  for (; tick <= 550; ++tick) {
    ASSERT_TRUE(rig.primary.Write(rig.Command(tick, kPrimary)));
    ASSERT_TRUE(rig.standby.Write(rig.Command(tick, kStandby)));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(testing::WaitFor([&] { return rig.Tick() == 550; }, 2.0));
  std::lock_guard<std::mutex> lock(rig.mutex);
  EXPECT_EQ(rig.switches, 1);
  EXPECT_EQ(rig.from_standby, 350);
  EXPECT_EQ(rig.last_instance, kStandby);
}

}  // namespace
}  // namespace stance::bus
