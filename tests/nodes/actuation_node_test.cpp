// ActuationNode over real Fast DDS in one process (shared memory, its own
// domain): a test participant plays the simulator, Phase I and Phase II,
// writes one tick's inputs and reads the command the node sends. Which
// command goes out, and when: Phase II's at once, Phase I's after the
// Phase II wait, safe damping at the deadline; inputs of another tick are
// never used; a state repeated after its command is answered again.
#include "stance/nodes/actuation_node.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <regex>
#include <thread>
#include <vector>

#include "stance/bus/stamps.hpp"

#include "clean_shm.hpp"
#include "nodes_test_support.hpp"
#include "test_domain.hpp"
#include "wait_for.hpp"

namespace stance::nodes {
namespace {

using stance::testing::KnowsWriters;
using stance::testing::WaitFor;

const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);
const int kDomain = stance::testing::TestDomain(86);  // STANCE_TEST_DOMAIN_BASE shifts it

constexpr Index kNq = 2;
constexpr double kLimit = 100.0;           // effort limit of both joints [N·m]
constexpr double kPosture[kNq] = {0.5, -1.0};
constexpr double kKp = 60.0;
constexpr double kPhase2WaitMs = 5.0, kDeadlineMs = 60.0;
constexpr std::uint32_t kUpstream = 10;    // the test's instance stamp of every producer

bus::BusOptions On(const char* name) { return testing::BusOn(kDomain, name); }

actuation::Actuation TwoJoints() {
  actuation::ActuationParameters p;
  p.effort_limit = VectorX::Constant(kNq, kLimit);
  p.posture = Eigen::Map<const VectorX>(kPosture, kNq);
  p.safe_kp = kKp;
  p.safe_kd = 0.0;
  return actuation::Actuation(p);
}

struct Received {
  msg::JointCommand command;
  std::int64_t at_ns;
};

/// The node with its participant, and the test's participant writing the
/// node's inputs and reading its commands; discovery done both ways.
class Rig {
 public:
  Rig()
      : node_bus_(On("actuation")),
        peer_(On("peer")),
        node_(node_bus_, Options(), Timing(), TwoJoints()),
        states_(peer_.MakeWriter<msg::RobotState>()),
        phase1_(peer_.MakeWriter<msg::ContactSolution>(bus::kPhase1Topic)),
        phase2_(peer_.MakeWriter<msg::ContactSolution>(bus::kPhase2Topic)),
        reader_(peer_.MakeReader<msg::JointCommand>(
            [this](const msg::JointCommand& c, std::int64_t taken_ns) {
              std::lock_guard<std::mutex> lock(mutex_);
              got_.push_back({c, taken_ns});
            })) {}
  ~Rig() { peer_.Stop(); }  // no callback into got_ after this

  /// Both sides of every topic matched: the node's readers each see one
  /// writer (its exit line's counts) and the test's reader sees the node
  /// (testing::KnowsWriters: both sides, the control topics are best effort).
  bool Matched() {
    static const std::regex all("robot_state \\d+/1, phase1 \\d+/1, phase2 \\d+/1");
    return WaitFor([&] {
      return states_.matched() >= 1 && phase1_.matched() >= 1 && phase2_.matched() >= 1 &&
             node_.out().downstream() >= 1 && KnowsWriters(reader_) &&
             std::regex_search(node_.Detail(), all);
    }, 10.0);
  }

  /// The state of `tick` at joint angles q (at rest), written; true once
  /// the node took it.
  bool State(std::uint64_t tick, const double (&q)[kNq]) {
    msg::RobotState s;
    Stamp(s.header(), tick, bus::Stage::kSimulator);
    s.nq(kNq);
    s.timing(0);
    for (Index j = 0; j < kNq; ++j) s.q()[j] = q[j];
    const std::uint64_t before = node_.report().counters().inputs.load();
    return states_.Write(s) &&
           WaitFor([&] { return node_.report().counters().inputs.load() > before; }, 5.0);
  }
  /// A solution of `tick` with `status` and torques x from Phase `phase`.
  bool Solution(int phase, std::uint64_t tick, contact::PhaseStatus status,
                const double (&x)[kNq]) {
    msg::ContactSolution m;
    Stamp(m.header(), tick, phase == 1 ? bus::Stage::kPhase1 : bus::Stage::kPhase2);
    m.phase(static_cast<std::uint32_t>(phase));
    m.status(static_cast<std::uint32_t>(status));
    m.nq(kNq);
    for (Index j = 0; j < kNq; ++j) m.x()[j] = x[j];
    return (phase == 1 ? phase1_ : phase2_).Write(m);
  }

  /// Commands received so far, waiting up to `seconds` for `count` of them.
  std::vector<Received> Commands(std::size_t count, double seconds = 5.0) {
    WaitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return got_.size() >= count;
    }, seconds);
    std::lock_guard<std::mutex> lock(mutex_);
    return got_;
  }
  ActuationNode& node() { return node_; }

 private:
  static bus::NodeOptions Options() {
    bus::NodeOptions o;
    o.bus = On("actuation");
    o.takeover_ms = 3.0;
    return o;
  }
  static ActuationTiming Timing() {
    ActuationTiming t;
    t.phase2_wait_ms = kPhase2WaitMs;
    t.deadline_ms = kDeadlineMs;
    return t;
  }
  static void Stamp(msg::TickHeader& h, std::uint64_t tick, bus::Stage from) {
    testing::StampFrom(h, tick, from, kUpstream);
  }

  bus::Bus node_bus_, peer_;
  ActuationNode node_;
  bus::Writer<msg::RobotState> states_;
  bus::Writer<msg::ContactSolution> phase1_, phase2_;
  std::mutex mutex_;
  std::vector<Received> got_;
  bus::Reader<msg::JointCommand> reader_;
};

using contact::PhaseStatus;
constexpr double kAtPosture[kNq] = {kPosture[0], kPosture[1]};
constexpr double kOne[kNq] = {1.0, -1.0}, kTwo[kNq] = {2.0, 500.0};

std::int64_t Ms(double ms) { return static_cast<std::int64_t>(ms * 1e6); }

// Starts every test: matched both ways, then tick 1's state, Phase I's and
// Phase II's solutions (the first sample of each input is held up to the
// takeover delay, so the warm-up tick is not timed).
void WarmUp(Rig& rig) {
  ASSERT_TRUE(rig.Matched()) << rig.node().Detail();
  ASSERT_TRUE(rig.State(1, kAtPosture));
  ASSERT_TRUE(rig.Solution(1, 1, PhaseStatus::kSolved, kOne));
  ASSERT_TRUE(rig.Solution(2, 1, PhaseStatus::kSolved, kOne));
  const auto got = rig.Commands(1);
  ASSERT_EQ(got.size(), 1u);
  ASSERT_EQ(got[0].command.header().tick(), 1u);
}

TEST(ActuationNode, PhaseTwoSolutionIsSentAtOnceClampedToTheEffortLimits) {
  Rig rig;
  WarmUp(rig);
  ASSERT_TRUE(rig.State(2, kAtPosture));
  ASSERT_TRUE(rig.Solution(1, 2, PhaseStatus::kSolved, kOne));
  const std::int64_t sent = bus::NowNs();
  ASSERT_TRUE(rig.Solution(2, 2, PhaseStatus::kSolved, kTwo));
  const auto got = rig.Commands(2);
  ASSERT_EQ(got.size(), 2u);
  const msg::JointCommand& c = got[1].command;
  EXPECT_EQ(c.header().tick(), 2u);
  EXPECT_EQ(c.mode(), static_cast<std::uint32_t>(actuation::Mode::kNormal));
  EXPECT_EQ(c.nq(), static_cast<std::uint32_t>(kNq));
  EXPECT_EQ(c.tau()[0], 2.0);
  EXPECT_EQ(c.tau()[1], kLimit) << "clamped to the effort limit";
  EXPECT_EQ(c.saturated(), 1u);
  EXPECT_EQ(c.phase2_status(), 0u);
  EXPECT_LT(got[1].at_ns - sent, Ms(kDeadlineMs)) << "sent on Phase II's arrival, not at the deadline";
  EXPECT_EQ(c.header().instance()[static_cast<std::size_t>(bus::Stage::kPhase2)], kUpstream)
      << "stamped from Phase II's solution";
}

TEST(ActuationNode, PhaseOneAloneFallsBackAfterThePhaseTwoWait) {
  Rig rig;
  WarmUp(rig);
  const std::uint64_t fallbacks = rig.node().report().counters().fallbacks.load();
  ASSERT_TRUE(rig.State(2, kAtPosture));
  const std::int64_t sent = bus::NowNs();
  ASSERT_TRUE(rig.Solution(1, 2, PhaseStatus::kSolved, kOne));
  const auto got = rig.Commands(2);
  ASSERT_EQ(got.size(), 2u);
  const msg::JointCommand& c = got[1].command;
  EXPECT_EQ(c.header().tick(), 2u);
  EXPECT_EQ(c.mode(), static_cast<std::uint32_t>(actuation::Mode::kFallback));
  EXPECT_EQ(c.reason(), static_cast<std::uint32_t>(actuation::Reason::kPhase2Late));
  EXPECT_EQ(c.tau()[0], kOne[0]);
  EXPECT_EQ(c.tau()[1], kOne[1]);
  EXPECT_EQ(c.phase2_status(), 99u) << "no Phase II solution";
  EXPECT_GE(got[1].at_ns - sent, Ms(kPhase2WaitMs)) << "Phase II's wait was not waited";
  EXPECT_EQ(rig.node().report().counters().fallbacks.load(), fallbacks + 1);
}

TEST(ActuationNode, NoSolutionIsSafeDampingTowardThePostureAtTheDeadline) {
  Rig rig;
  WarmUp(rig);  // one command from a solution: no steady run yet, so no feed-forward
  const std::uint64_t safe = rig.node().report().counters().safe.load();
  const double off[kNq] = {kPosture[0] + 0.1, kPosture[1] - 0.2};
  const std::int64_t sent = bus::NowNs();
  ASSERT_TRUE(rig.State(2, off));
  const auto got = rig.Commands(2);
  ASSERT_EQ(got.size(), 2u);
  const msg::JointCommand& c = got[1].command;
  EXPECT_EQ(c.header().tick(), 2u);
  EXPECT_EQ(c.mode(), static_cast<std::uint32_t>(actuation::Mode::kSafe));
  EXPECT_EQ(c.reason(), static_cast<std::uint32_t>(actuation::Reason::kInputsStale));
  EXPECT_NEAR(c.tau()[0], -kKp * 0.1, 1e-9);
  EXPECT_NEAR(c.tau()[1], kKp * 0.2, 1e-9);
  EXPECT_GE(got[1].at_ns - sent, Ms(kDeadlineMs)) << "safe before the deadline";
  EXPECT_EQ(rig.node().report().counters().safe.load(), safe + 1);
}

// Tick k (after ticks 1..k-1, one command each) at the posture, answered
// by Phase II with `tau`: its command is the k-th.
void AnsweredByPhaseTwo(Rig& rig, std::uint64_t k, const double (&tau)[kNq]) {
  ASSERT_TRUE(rig.State(k, kAtPosture));
  ASSERT_TRUE(rig.Solution(2, k, PhaseStatus::kSolved, tau));
  ASSERT_EQ(rig.Commands(k).size(), k);
}

// After WarmUp (tick 1): ticks 2..11 answered by Phase II with `tau`, so 11
// commands from a solution in a row.
void SteadyRun(Rig& rig, const double (&tau)[kNq]) {
  for (std::uint64_t k = 2; k <= 11; ++k) AnsweredByPhaseTwo(rig, k, tau);
}

TEST(ActuationNode, SafeModeAfterASteadyRunKeepsItsLastTorquesAsFeedForward) {
  Rig rig;
  WarmUp(rig);
  SteadyRun(rig, kOne);
  const double off[kNq] = {kPosture[0] + 0.1, kPosture[1] - 0.2};
  ASSERT_TRUE(rig.State(12, off));
  const auto got = rig.Commands(12);
  ASSERT_EQ(got.size(), 12u);
  const msg::JointCommand& c = got[11].command;
  EXPECT_EQ(c.header().tick(), 12u);
  EXPECT_EQ(c.mode(), static_cast<std::uint32_t>(actuation::Mode::kSafe));
  // τ = τ_hold + kp (q_posture − q): τ_hold is tick 11's command (kOne)
  EXPECT_NEAR(c.tau()[0], kOne[0] - kKp * 0.1, 1e-9);
  EXPECT_NEAR(c.tau()[1], kOne[1] + kKp * 0.2, 1e-9);
}

TEST(ActuationNode, AClampedCommandIsNeverSafeModesFeedForward) {
  // A rogue's 10⁶ N·m, clamped, held through the safe ticks after it would
  // push the robot for as long as they last.
  Rig rig;
  WarmUp(rig);
  SteadyRun(rig, kOne);
  ASSERT_TRUE(rig.State(12, kAtPosture));
  ASSERT_TRUE(rig.Solution(2, 12, PhaseStatus::kSolved, kTwo));  // joint 1 clamped to 100
  ASSERT_EQ(rig.Commands(12).size(), 12u);
  ASSERT_TRUE(rig.State(13, kAtPosture));
  const auto got = rig.Commands(13);
  ASSERT_EQ(got.size(), 13u);
  EXPECT_EQ(got[11].command.saturated(), 1u);
  const msg::JointCommand& c = got[12].command;
  EXPECT_EQ(c.mode(), static_cast<std::uint32_t>(actuation::Mode::kSafe));
  EXPECT_NEAR(c.tau()[0], kOne[0], 1e-9) << "tick 11's torques, not tick 12's";
  EXPECT_NEAR(c.tau()[1], kOne[1], 1e-9);
}

TEST(ActuationNode, SolutionOfAnOlderTickIsStaleAndNeverSent) {
  Rig rig;
  WarmUp(rig);
  ASSERT_TRUE(rig.State(2, kAtPosture));
  const std::uint64_t stale = rig.node().report().counters().stale.load();
  ASSERT_TRUE(rig.Solution(2, 1, PhaseStatus::kSolved, kTwo));  // tick 1's, again, late
  ASSERT_TRUE(WaitFor([&] { return rig.node().report().counters().stale.load() > stale; }, 5.0))
      << rig.node().report().Json();
  const auto got = rig.Commands(2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].command.header().tick(), 2u);
  EXPECT_EQ(got[1].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kSafe))
      << "tick 1's torques were used for tick 2";
}

TEST(ActuationNode, AStateRefusedByItsTickGetsASafeCommandForTheNextTickAtTheDeadline) {
  // The state after command 2 comes with an old tick, then the one after
  // command 3 with a tick far ahead (a rogue's, the simulator's own hidden
  // by ownership): each is the next tick's state, unusable. Safe mode from
  // the last usable angles (tick 2's, at the posture: zero torque), not the
  // refused ones.
  Rig rig;
  WarmUp(rig);
  AnsweredByPhaseTwo(rig, 2, kOne);
  const std::uint64_t safe = rig.node().report().counters().safe.load();
  const double off[kNq] = {kPosture[0] + 0.1, kPosture[1] - 0.2};
  std::int64_t sent = bus::NowNs();
  ASSERT_TRUE(rig.State(0, off));
  auto got = rig.Commands(3);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2].command.header().tick(), 3u);
  EXPECT_EQ(got[2].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kSafe));
  EXPECT_NEAR(got[2].command.tau()[0], 0.0, 1e-9) << "from the refused state's angles";
  EXPECT_NEAR(got[2].command.tau()[1], 0.0, 1e-9);
  EXPECT_GE(got[2].at_ns - sent, Ms(kDeadlineMs)) << "safe before the deadline";
  sent = bus::NowNs();
  ASSERT_TRUE(rig.State(1000000000000ull, off));
  got = rig.Commands(4);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[3].command.header().tick(), 4u);
  EXPECT_EQ(got[3].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kSafe));
  EXPECT_GE(got[3].at_ns - sent, Ms(kDeadlineMs));
  EXPECT_EQ(rig.node().report().counters().safe.load(), safe + 2);
  // The simulator's own state 5 is answered as any.
  ASSERT_TRUE(rig.State(5, kAtPosture));
  ASSERT_TRUE(rig.Solution(2, 5, PhaseStatus::kSolved, kOne));
  got = rig.Commands(5);
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[4].command.header().tick(), 5u);
  EXPECT_EQ(got[4].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kNormal));
}

TEST(ActuationNode, AStateRefusedByItsTickWhileATickIsOpenAddsNoCommand) {
  // State 2 waits for its solutions: a stale state then is no next tick.
  Rig rig;
  WarmUp(rig);
  ASSERT_TRUE(rig.State(2, kAtPosture));
  ASSERT_TRUE(rig.State(0, kAtPosture));
  ASSERT_TRUE(rig.Solution(2, 2, PhaseStatus::kSolved, kOne));
  ASSERT_EQ(rig.Commands(2).size(), 2u);
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(2 * kDeadlineMs)));
  const auto got = rig.Commands(3, 0.0);
  ASSERT_EQ(got.size(), 2u) << "a command for tick " << got.back().command.header().tick();
  EXPECT_EQ(got[1].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kNormal));
}

TEST(ActuationNode, StateRepeatedAfterItsCommandIsAnsweredWithThatCommandAgain) {
  Rig rig;
  WarmUp(rig);
  AnsweredByPhaseTwo(rig, 2, kOne);
  ASSERT_TRUE(rig.State(2, kAtPosture));  // the simulator's re-send: command 2 was lost
  const auto got = rig.Commands(3);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2].command.header().tick(), 2u);
  EXPECT_EQ(got[2].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kNormal));
  EXPECT_EQ(got[2].command.tau()[0], kOne[0]);
  EXPECT_GT(got[2].command.header().published_ns()[static_cast<std::size_t>(bus::Stage::kActuation)],
            got[1].command.header().published_ns()[static_cast<std::size_t>(bus::Stage::kActuation)])
      << "a fresh publish stamp";
}

// After WarmUp (tick 1): tick 2's state, no solution: a safe command at the deadline.
void AnswerTickTwoInSafeMode(Rig& rig) {
  ASSERT_TRUE(rig.State(2, kAtPosture));
  const auto got = rig.Commands(2);
  ASSERT_EQ(got.size(), 2u);
  ASSERT_EQ(got[1].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kSafe));
}

// The third command: tick 2 again, in normal mode, Phase II's torques kOne.
void ExpectTickTwoAgainWithPhaseTwo(const std::vector<Received>& got) {
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2].command.header().tick(), 2u);
  EXPECT_EQ(got[2].command.mode(), static_cast<std::uint32_t>(actuation::Mode::kNormal));
  EXPECT_EQ(got[2].command.tau()[1], kOne[1]);
}

TEST(ActuationNode, StateRepeatedAfterASafeCommandWithoutSolutionsWaitsForThemAgain) {
  // At start-up the chain's readers match one by one: the first answer may
  // be safe for want of any solution, and the simulator's re-send of that
  // state is then answered afresh, by the solutions that came since.
  Rig rig;
  WarmUp(rig);
  AnswerTickTwoInSafeMode(rig);
  ASSERT_TRUE(rig.State(2, kAtPosture));
  ASSERT_TRUE(rig.Solution(2, 2, PhaseStatus::kSolved, kOne));
  ExpectTickTwoAgainWithPhaseTwo(rig.Commands(3));
}

TEST(ActuationNode, SolutionsOfAReSentStateThatComeBeforeItAreUsedWhenItComes) {
  // The chain's answer to the simulator's re-send of a state answered in
  // safe mode can reach actuation before the re-sent state does (the
  // composed controller on one CPU: every time). Those solutions are held,
  // and the re-sent state is answered with them at once.
  Rig rig;
  WarmUp(rig);
  AnswerTickTwoInSafeMode(rig);
  const std::uint64_t stale = rig.node().report().counters().stale.load();
  ASSERT_TRUE(rig.Solution(1, 2, PhaseStatus::kSolved, kTwo));
  ASSERT_TRUE(rig.Solution(2, 2, PhaseStatus::kSolved, kOne));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(rig.Commands(2).size(), 2u) << "a command without its state";
  const std::int64_t sent = bus::NowNs();
  ASSERT_TRUE(rig.State(2, kAtPosture));
  const auto got = rig.Commands(3);
  ExpectTickTwoAgainWithPhaseTwo(got);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_LT(got[2].at_ns - sent, Ms(kDeadlineMs)) << "waited for the deadline";
  EXPECT_EQ(rig.node().report().counters().stale.load(), stale) << "the solutions were refused";
}

}  // namespace
}  // namespace stance::nodes
