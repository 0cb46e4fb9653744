// Bus over real Fast DDS in one process (shared memory, own domain): the QoS
// profiles load, samples arrive intact, and exclusive ownership with the
// failover profiles' deadline hands a topic to the standby when the owner
// goes quiet.
#include "stance/bus/bus.hpp"

#include <gtest/gtest.h>

#include "clean_shm.hpp"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

namespace stance::bus {
namespace {

constexpr int kDomain = 31;

const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);

template <class Predicate>
bool WaitFor(Predicate done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

BusOptions Options(const char* name, const std::string& qos_file = "") {
  BusOptions o;
  o.domain = kDomain;
  o.name = name;
  o.qos_file = qos_file;
  return o;
}
const std::string kFailoverQos = STANCE_SOURCE_DIR "/deploy/qos/stance_failover.xml";

TEST(Bus, UnknownProfileAndMissingFileAreNamed) {
  BusOptions o = Options("bad");
  o.transport = "carrier_pigeon";
  try {
    Bus b(o);
    FAIL() << "expected BusError";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("carrier_pigeon"), std::string::npos) << e.what();
  }
  o.transport = "shm";
  o.qos_file = "/nonexistent/profiles.xml";
  EXPECT_THROW(Bus{o}, BusError);
}

TEST(Bus, SampleArrivesIntactWithItsTick) {
  Bus pub(Options("pub")), sub(Options("sub"));
  std::atomic<int> got{0};
  std::atomic<std::uint64_t> tick{0};
  std::atomic<double> q3{0.0};
  auto reader = sub.MakeReader<msg::RobotState>([&](const msg::RobotState& s, std::int64_t taken) {
    tick = s.header().tick();
    q3 = s.q()[3];
    EXPECT_GT(taken, 0);
    ++got;
  });
  auto writer = pub.MakeWriter<msg::RobotState>();
  ASSERT_TRUE(WaitFor([&] { return writer.matched() > 0; }, 10.0)) << "no match";
  msg::RobotState s;
  BeginTick(s.header(), 42, 0.042);
  s.q()[3] = 1.5;
  ASSERT_TRUE(writer.Write(s));
  ASSERT_TRUE(WaitFor([&] { return got.load() > 0; }, 5.0));
  EXPECT_EQ(tick.load(), 42u);
  EXPECT_EQ(q3.load(), 1.5);
  EXPECT_EQ(reader.counters().samples.load(), 1u);
}

TEST(Bus, WithFailoverQosTheStrongerWriterOwnsTheTopicAndTheStandbyTakesOverWhenItStops) {
  Bus weak_bus(Options("weak", kFailoverQos)), strong_bus(Options("strong", kFailoverQos)),
      sub(Options("sub", kFailoverQos));
  std::atomic<int> from_weak{0}, from_strong{0};
  auto reader = sub.MakeReader<msg::JointCommand>([&](const msg::JointCommand& c, std::int64_t) {
    (c.header().instance()[4] == 20 ? from_strong : from_weak)++;
  });
  auto weak = weak_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 10);
  auto strong =
      strong_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 20);
  ASSERT_TRUE(WaitFor([&] { return weak.matched() > 0 && strong.matched() > 0; }, 10.0));
  msg::JointCommand w, s;
  w.header().instance()[4] = 10;
  s.header().instance()[4] = 20;
  // Both publish every millisecond: the strong one is delivered. The weak
  // one gets through only while the strong one misses its 5 ms deadline,
  // which a loaded 2-core host does now and then between two writes.
  for (int k = 0; k < 20; ++k) {  // warm-up: both discovered and alive
    weak.Write(w);
    strong.Write(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  from_weak = 0;
  from_strong = 0;
  for (int k = 0; k < 200; ++k) {
    w.header().tick(k);
    s.header().tick(k);
    weak.Write(w);
    strong.Write(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::printf("owner delivered %d, standby %d of 200\n", from_strong.load(), from_weak.load());
  EXPECT_GT(from_strong.load(), 150);
  EXPECT_LT(from_weak.load(), 20);
  from_weak = 0;
  // The strong writer stops writing (as if killed): after its 5 ms deadline
  // the weak one's samples get through.
  const auto quiet = std::chrono::steady_clock::now();
  int k = 200;
  while (from_weak.load() == 0 && std::chrono::steady_clock::now() - quiet < std::chrono::seconds(2)) {
    w.header().tick(k++);
    weak.Write(w);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double handover_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - quiet).count();
  ASSERT_GT(from_weak.load(), 0) << "the standby never took over";
  std::printf("handover after the owner went quiet: %.1f ms\n", handover_ms);
  EXPECT_LT(handover_ms, 100.0);
}

TEST(Bus, WithDefaultQosTheStrongerWriterOwnsTheTopic) {
  Bus weak_bus(Options("weak")), strong_bus(Options("strong")), sub(Options("sub"));
  std::atomic<int> from_weak{0}, from_strong{0};
  auto reader = sub.MakeReader<msg::JointCommand>([&](const msg::JointCommand& c, std::int64_t) {
    (c.header().instance()[4] == 20 ? from_strong : from_weak)++;
  });
  auto weak = weak_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 10);
  auto strong =
      strong_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 20);
  ASSERT_TRUE(WaitFor([&] { return weak.matched() > 0 && strong.matched() > 0; }, 10.0));
  msg::JointCommand w, s;
  w.header().instance()[4] = 10;
  s.header().instance()[4] = 20;
  // Warm-up: until the reader has discovered the owner (matched() is the
  // writers' side of discovery; the reader's may come later).
  ASSERT_TRUE(WaitFor(
      [&] {
        strong.Write(s);
        weak.Write(w);
        return from_strong.load() >= 20;
      },
      10.0));
  from_weak = 0;
  from_strong = 0;
  for (int k = 0; k < 100; ++k) {
    w.header().tick(k);
    s.header().tick(k);
    weak.Write(w);
    strong.Write(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // No deadline here: the owner keeps the topic however late it writes. (KEEP_LAST 2 may
  // replace a sample the reader has not taken yet on a loaded machine: most, not all,
  // of the owner's samples arrive.)
  EXPECT_GT(from_strong.load(), 50);
  EXPECT_EQ(from_weak.load(), 0);
}

}  // namespace
}  // namespace stance::bus
