// EstimatorNode over real Fast DDS in one process (shared memory, its own
// domain) with the quadruped of deploy/robots: a test participant plays the
// simulator and reads the contact problems. Each usable state is answered
// with the problem the estimator library computes for it in-process; a
// non-finite state with a problem of status bad state (so the tick is not
// lost); an older tick is stale and not answered.
#include "stance/nodes/estimator_node.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "stance/bus/convert.hpp"
#include "stance/bus/stamps.hpp"
#include "stance/estimator/estimator.hpp"

#include "clean_shm.hpp"
#include "nodes_test_support.hpp"
#include "test_domain.hpp"
#include "wait_for.hpp"

namespace stance::nodes {
namespace {

using stance::testing::KnowsWriters;
using stance::testing::WaitFor;

const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);
const int kDomain = stance::testing::TestDomain(87);  // STANCE_TEST_DOMAIN_BASE shifts it
const char* const kRobot = STANCE_SOURCE_DIR "/deploy/robots/quadruped.json";
constexpr std::uint32_t kSimulator = 10;  // the test's instance stamp of the simulator

bus::BusOptions On(const char* name) { return testing::BusOn(kDomain, name); }

bus::NodeOptions NodeOn() {
  bus::NodeOptions o;
  o.bus = On("estimator");
  return o;
}

/// The node with its participant and robot; the test's participant writing
/// states and reading problems; discovery done both ways.
class Rig {
 public:
  Rig()
      : robot_(config::LoadStandConfigFile(kRobot)),
        node_bus_(On("estimator")),
        peer_(On("sim")),
        node_(node_bus_, NodeOn(), robot_, 0.0),
        states_(peer_.MakeWriter<msg::RobotState>()),
        reader_(peer_.MakeReader<msg::ContactProblem>(
            [this](const msg::ContactProblem& p, std::int64_t) {
              std::lock_guard<std::mutex> lock(mutex_);
              got_.push_back(p);
            })) {}
  ~Rig() { peer_.Stop(); }  // no callback into got_ after this

  bool Matched() {
    return WaitFor([&] {
      return states_.matched() >= 1 && node_.out().downstream() >= 1 && KnowsWriters(reader_);
    }, 10.0);
  }
  /// `state` as tick `tick`'s robot state, written.
  bool Write(std::uint64_t tick, const RobotState& state) {
    msg::RobotState m;
    if (bus::ToMessage(state, m) != nullptr) return false;
    testing::StampFrom(m.header(), tick, bus::Stage::kSimulator, kSimulator);
    m.header().sim_time(robot_.config.h * static_cast<double>(tick));
    return states_.Write(m);
  }
  /// Problems received so far, waiting up to `seconds` for `count` of them.
  std::vector<msg::ContactProblem> Problems(std::size_t count, double seconds = 5.0) {
    WaitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return got_.size() >= count;
    }, seconds);
    std::lock_guard<std::mutex> lock(mutex_);
    return got_;
  }
  /// The first problem of tick `tick`, waiting up to `seconds` for it (an
  /// answer to a re-sent state 0 of WarmUp may still come after it returned,
  /// so the count of problems does not tell which tick came). nullopt: none.
  std::optional<msg::ContactProblem> ProblemOf(std::uint64_t tick, double seconds = 5.0) {
    std::optional<msg::ContactProblem> found;
    WaitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const msg::ContactProblem& p : got_) {
        if (p.header().tick() == tick) {
          found = p;
          return true;
        }
      }
      return false;
    }, seconds);
    return found;
  }
  const config::RobotSetup& robot() const { return robot_; }
  EstimatorNode& node() { return node_; }

 private:
  config::RobotSetup robot_;
  bus::Bus node_bus_, peer_;
  EstimatorNode node_;
  bus::Writer<msg::RobotState> states_;
  std::mutex mutex_;
  std::vector<msg::ContactProblem> got_;
  bus::Reader<msg::ContactProblem> reader_;
};

// The simulator repeats state 0 until the chain answers: so does the test,
// until the node's reader has matched and answered (its first sample is held
// up to the takeover delay).
void WarmUp(Rig& rig) {
  ASSERT_TRUE(rig.Matched());
  for (int i = 0; i < 100 && rig.Problems(1, 0.05).empty(); ++i) {
    ASSERT_TRUE(rig.Write(0, rig.robot().nominal));
  }
  ASSERT_FALSE(rig.Problems(1).empty()) << "no answer to state 0";
}

TEST(EstimatorNode, StandingStateIsAnsweredWithTheLibrarysContactProblem) {
  Rig rig;
  WarmUp(rig);
  ASSERT_TRUE(rig.Write(1, rig.robot().nominal));
  const std::optional<msg::ContactProblem> got = rig.ProblemOf(1);
  ASSERT_TRUE(got.has_value()) << "no answer to state 1";
  const msg::ContactProblem& m = *got;
  ASSERT_EQ(m.status(), static_cast<std::uint32_t>(estimator::EstimateStatus::kOk));
  EXPECT_EQ(m.header().instance()[static_cast<std::size_t>(bus::Stage::kSimulator)], kSimulator);
  EXPECT_EQ(m.header().instance()[static_cast<std::size_t>(bus::Stage::kEstimator)], 10u);
  contact::ContactProblem from_node;
  ASSERT_EQ(bus::FromMessage(m, from_node), nullptr);
  EXPECT_EQ(from_node.contacts(), 4) << "the quadruped stands on its four feet";

  // The same two ticks in-process, from a robot of the same config.
  config::RobotSetup robot(config::LoadStandConfigFile(kRobot));
  estimator::Workspace workspace(robot.model);
  estimator::MotionSample sample = robot.motion.MakeSample();
  contact::ContactProblem expected;
  for (std::uint64_t tick : {0u, 1u}) {
    RobotState state = robot.nominal;
    state.time = robot.config.h * static_cast<double>(tick);
    robot.motion.Next(state, workspace.feet(), sample);
    ASSERT_EQ(estimator::Estimate(robot.model, robot.estimator_parameters(), state, sample,
                                  workspace, expected),
              estimator::EstimateStatus::kOk);
  }
  EXPECT_TRUE(from_node.M.isApprox(expected.M, 1e-12));
  EXPECT_TRUE(from_node.f.isApprox(expected.f, 1e-12));
  EXPECT_TRUE(from_node.N.isApprox(expected.N, 1e-12));
  EXPECT_LT((from_node.qdd_des - expected.qdd_des).norm(), 1e-9);
}

TEST(EstimatorNode, NonFiniteStateIsAnsweredWithABadStateProblem) {
  Rig rig;
  WarmUp(rig);
  const std::uint64_t rejected = rig.node().report().counters().rejected.load();
  RobotState bad = rig.robot().nominal;
  bad.q[0] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(rig.Write(1, bad));
  const std::optional<msg::ContactProblem> got = rig.ProblemOf(1);
  ASSERT_TRUE(got.has_value()) << "no answer to state 1";
  EXPECT_EQ(got->status(), static_cast<std::uint32_t>(estimator::EstimateStatus::kBadState));
  EXPECT_EQ(rig.node().report().counters().rejected.load(), rejected + 1);
  EXPECT_EQ(rig.node().report().counters().failures.load(), 0u) << "the input's fault, not ours";
}

TEST(EstimatorNode, OlderTickIsStaleAndNotAnswered) {
  Rig rig;
  WarmUp(rig);
  ASSERT_TRUE(rig.Write(5, rig.robot().nominal));
  ASSERT_TRUE(WaitFor([&] { return rig.Problems(1).back().header().tick() == 5u; }, 5.0));
  const std::uint64_t stale = rig.node().report().counters().stale.load();
  ASSERT_TRUE(rig.Write(3, rig.robot().nominal));
  ASSERT_TRUE(WaitFor([&] { return rig.node().report().counters().stale.load() > stale; }, 5.0));
  ASSERT_TRUE(rig.Write(6, rig.robot().nominal));
  ASSERT_TRUE(WaitFor([&] { return rig.Problems(1).back().header().tick() == 6u; }, 5.0));
  for (const msg::ContactProblem& p : rig.Problems(1)) EXPECT_NE(p.header().tick(), 3u);
}

}  // namespace
}  // namespace stance::nodes
