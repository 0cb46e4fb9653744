// The failover QoS (deploy/qos/stance_failover.xml) over real Fast DDS in one
// process: with two writers of strength 10 and 20 the reader gets the
// stronger one's samples, and when it goes quiet its 4 ms deadline hands
// the topic to the standby. A binary of its own: one profiles file per
// process (bus_test.cpp has the default file's tests).
#include <gtest/gtest.h>

#include <cstdio>

#include "bus_test_support.hpp"
#include "clean_shm.hpp"

namespace stance::bus {
namespace {

const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);
const std::string kFailoverQos = STANCE_SOURCE_DIR "/deploy/qos/stance_failover.xml";

}  // namespace

namespace testing {
const int kTestDomain = 32;
}  // namespace testing

namespace {
using testing::TwoWriters;

TEST(Bus, WithFailoverQosTheStrongerWriterOwnsTheTopicAndTheStandbyTakesOverWhenItStops) {
  TwoWriters rig(kFailoverQos);
  ASSERT_TRUE(rig.Matched());
  std::atomic<int>& from_weak = rig.from_weak;
  std::atomic<int>& from_strong = rig.from_strong;
  auto& weak = rig.weak;
  auto& strong = rig.strong;
  auto& w = rig.w;
  auto& s = rig.s;
  // Both publish every millisecond: the strong one is delivered. The weak
  // one gets through only while the strong one misses its 4 ms deadline,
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
  // The strong writer stops writing (as if killed): after its 4 ms deadline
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

}  // namespace
}  // namespace stance::bus
