// MotionCommandInbox: the newest command reaches the tick once; a silent
// driver is timed out to a stop once per silence; the next command resumes.
#include "stance/bus/motion_command_inbox.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "stance/core/allocation_counter.hpp"

namespace stance::bus {
namespace {

using Pick = MotionCommandInbox::Pick;
constexpr std::int64_t kMs = 1'000'000;

MotionCommand Trot(double speed) {
  MotionCommand c;
  c.gait = Gait::kTrot;
  c.forward_speed = speed;
  c.yaw_rate = 0.2;
  c.base_height = 0.3;
  return c;
}

TEST(MotionCommandInbox, NothingBeforeTheFirstCommandAndNoTimeoutEither) {
  MotionCommandInbox inbox(0.5);
  MotionCommand out;
  EXPECT_EQ(inbox.Take(0, out), Pick::kNone);
  EXPECT_EQ(inbox.Take(100'000 * kMs, out), Pick::kNone);  // 100 s, never a command
  EXPECT_EQ(inbox.timeouts(), 0u);
}

TEST(MotionCommandInbox, TheNewestCommandIsTakenOnce) {
  MotionCommandInbox inbox(0.5);
  inbox.Put(Trot(0.1), 0, 10 * kMs);
  inbox.Put(Trot(0.2), 1, 20 * kMs);
  MotionCommand out;
  ASSERT_EQ(inbox.Take(21 * kMs, out), Pick::kNew);
  EXPECT_EQ(out.forward_speed, 0.2);
  EXPECT_EQ(inbox.Take(22 * kMs, out), Pick::kNone);
  EXPECT_EQ(inbox.received(), 2u);
  EXPECT_EQ(inbox.last_sequence(), 1u);
}

TEST(MotionCommandInbox, SilenceLongerThanTheTimeoutStopsOnceKeepingHeight) {
  MotionCommandInbox inbox(0.5);
  MotionCommand out;
  inbox.Put(Trot(0.3), 0, 0);
  ASSERT_EQ(inbox.Take(1 * kMs, out), Pick::kNew);
  EXPECT_EQ(inbox.Take(500 * kMs, out), Pick::kNone);  // exactly the timeout: not yet
  ASSERT_EQ(inbox.Take(501 * kMs, out), Pick::kTimedOut);
  EXPECT_EQ(out.gait, Gait::kStand);
  EXPECT_EQ(out.forward_speed, 0.0);
  EXPECT_EQ(out.lateral_speed, 0.0);
  EXPECT_EQ(out.yaw_rate, 0.0);
  EXPECT_EQ(out.base_height, 0.3);
  EXPECT_EQ(inbox.Take(900 * kMs, out), Pick::kNone);  // once per silence
  EXPECT_EQ(inbox.timeouts(), 1u);
  inbox.Put(Trot(0.25), 7, 1000 * kMs);
  ASSERT_EQ(inbox.Take(1001 * kMs, out), Pick::kResumed);
  EXPECT_EQ(out.gait, Gait::kTrot);
  EXPECT_EQ(out.forward_speed, 0.25);
  ASSERT_EQ(inbox.Take(1502 * kMs, out), Pick::kTimedOut);  // a second silence
  EXPECT_EQ(inbox.timeouts(), 2u);
}

TEST(MotionCommandInbox, CommandsInTimeNeverTimeOut) {
  MotionCommandInbox inbox(0.5);
  MotionCommand out;
  for (int k = 0; k < 100; ++k) {
    inbox.Put(Trot(0.3), static_cast<std::uint64_t>(k), k * 400 * kMs);
    EXPECT_NE(inbox.Take(k * 400 * kMs + 399 * kMs, out), Pick::kTimedOut) << k;
  }
  EXPECT_EQ(inbox.timeouts(), 0u);
}

TEST(MotionCommandInbox, SilenceAfterAStopCommandIsNoTimeout) {
  MotionCommandInbox inbox(0.5);
  MotionCommand out;
  MotionCommand stop = Trot(0.0);
  stop.gait = Gait::kStand;
  stop.yaw_rate = 0.0;
  inbox.Put(stop, 0, 0);
  ASSERT_EQ(inbox.Take(0, out), Pick::kNew);
  EXPECT_EQ(inbox.Take(10'000 * kMs, out), Pick::kNone);
  EXPECT_EQ(inbox.timeouts(), 0u);
  inbox.Put(Trot(0.0), 1, 10'000 * kMs);  // trotting in place moves the feet: it times out
  ASSERT_EQ(inbox.Take(10'000 * kMs, out), Pick::kNew);
  EXPECT_EQ(inbox.Take(10'501 * kMs, out), Pick::kTimedOut);
}

TEST(MotionCommandInbox, ZeroTimeoutNeverStops) {
  MotionCommandInbox inbox(0.0);
  MotionCommand out;
  inbox.Put(Trot(0.3), 0, 0);
  ASSERT_EQ(inbox.Take(0, out), Pick::kNew);
  EXPECT_EQ(inbox.Take(3600'000 * kMs, out), Pick::kNone);
}

TEST(MotionCommandInbox, TakeAllocatesNothing) {
  MotionCommandInbox inbox(0.5);
  MotionCommand out;
  CountAllocations count;
  for (int k = 0; k < 10; ++k) {
    inbox.Put(Trot(0.1 * k), static_cast<std::uint64_t>(k), k * 1000 * kMs);
    inbox.Take(k * 1000 * kMs, out);
    inbox.Take(k * 1000 * kMs + 600 * kMs, out);
  }
  EXPECT_EQ(count.count(), 0u);
}

TEST(MotionCommandInbox, PutFromAnotherThreadHandsOverWholeCommands) {
  // Every command a writer thread puts has yaw_rate == 2 × forward_speed; the
  // tick side must never see a torn pair.
  MotionCommandInbox inbox(0.5);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int k = 0; k < 20000; ++k) {
      MotionCommand c = Trot(1e-4 * k);
      c.yaw_rate = 2.0 * c.forward_speed;
      inbox.Put(c, static_cast<std::uint64_t>(k), 0);
    }
    done.store(true);
  });
  MotionCommand out;
  long taken = 0;
  while (!done.load()) {
    if (inbox.Take(0, out) == Pick::kNew) {
      ++taken;
      ASSERT_EQ(out.yaw_rate, 2.0 * out.forward_speed);
    }
  }
  writer.join();
  EXPECT_GT(taken + (inbox.Take(0, out) == Pick::kNew ? 1 : 0), 0);
  EXPECT_EQ(inbox.received(), 20000u);
}

}  // namespace
}  // namespace stance::bus
