// Phase1Node and Phase2Node over real Fast DDS in one process (shared
// memory, their own domain): a test participant plays the estimator (and
// Phase I, for Phase II) and reads the solutions. Each answer is the one the
// contact library computes in-process for the same inputs; bad inputs are
// answered with status bad input; Phase II pairs its inputs by tick, in
// either order, and counts the ones it could not pair.
#include "stance/nodes/phase1_node.hpp"
#include "stance/nodes/phase2_node.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "stance/bus/convert.hpp"
#include "stance/bus/stamps.hpp"

#include "clean_shm.hpp"
#include "contact_fixtures.hpp"
#include "nodes_test_support.hpp"
#include "test_domain.hpp"
#include "wait_for.hpp"

namespace stance::nodes {
namespace {

using stance::testing::KnowsWriters;
using stance::testing::WaitFor;

const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);
const int kDomain = stance::testing::TestDomain(88);  // STANCE_TEST_DOMAIN_BASE shifts it
constexpr std::uint32_t kUpstream = 10;  // the test's instance stamp of every producer

bus::BusOptions On(const char* name) { return testing::BusOn(kDomain, name); }
bus::NodeOptions NodeOn(const char* name) {
  bus::NodeOptions o;
  o.bus = On(name);
  return o;
}
void Stamp(msg::TickHeader& h, std::uint64_t tick, bus::Stage from) {
  testing::StampFrom(h, tick, from, kUpstream);
}

contact::ContactProblem Problem(unsigned seed) {
  std::mt19937 rng(seed);
  return stance::testing::RandomContactProblem(rng, 4, 12);
}
msg::ContactProblem ProblemMessage(const contact::ContactProblem& p, std::uint64_t tick) {
  msg::ContactProblem m;
  std::vector<Index> feet;
  for (Index i = 0; i < p.contacts(); ++i) feet.push_back(i);
  EXPECT_EQ(bus::ToMessage(p, feet, m), nullptr);
  Stamp(m.header(), tick, bus::Stage::kEstimator);
  m.status(0);
  return m;
}

/// Solutions on one topic, as they come. The reader's callback shares the
/// list, so a sample that arrives while a test ends writes into live memory.
class Solutions {
 public:
  Solutions(bus::Bus& bus, const std::string& topic)
      : got_(std::make_shared<Got>()),
        reader_(bus.MakeReader<msg::ContactSolution>(
            [got = got_](const msg::ContactSolution& s, std::int64_t) {
              std::lock_guard<std::mutex> lock(got->mutex);
              got->samples.push_back(s);
            },
            topic)) {}
  std::vector<msg::ContactSolution> Wait(std::size_t count, double seconds = 5.0) {
    WaitFor([&] {
      std::lock_guard<std::mutex> lock(got_->mutex);
      return got_->samples.size() >= count;
    }, seconds);
    std::lock_guard<std::mutex> lock(got_->mutex);
    return got_->samples;
  }
  /// The reader's side of the match (testing::KnowsWriters).
  bool Matched() const { return KnowsWriters(reader_); }

 private:
  struct Got {
    std::mutex mutex;
    std::vector<msg::ContactSolution> samples;
  };
  std::shared_ptr<Got> got_;
  bus::Reader<msg::ContactSolution> reader_;
};

contact::Phase1Parameters Phase1Cold() {
  contact::Phase1Parameters p;
  p.warm_start = false;  // each tick from scratch: the node's answer and ours are the same solve
  return p;
}
contact::Phase2Parameters Phase2Cold() {
  contact::Phase2Parameters p;
  p.warm_start = false;
  return p;
}

TEST(Phase1Node, AnswersEachProblemWithTheLibrarysSolution) {
  bus::Bus node_bus(On("phase1")), peer(On("estimator"));
  Phase1Node node(node_bus, NodeOn("phase1"), Phase1Cold());
  auto problems = peer.MakeWriter<msg::ContactProblem>();
  Solutions solutions(peer, bus::kPhase1Topic);
  ASSERT_TRUE(WaitFor(
      [&] { return problems.matched() >= 1 && node.out().downstream() >= 1 && solutions.Matched(); },
      10.0));
  const contact::ContactProblem problem = Problem(3);
  // Problem 0 again until answered: the node's reader matches in its own time.
  for (int i = 0; i < 100 && solutions.Wait(1, 0.05).empty(); ++i) {
    ASSERT_TRUE(problems.Write(ProblemMessage(problem, 0)));
  }
  ASSERT_GE(solutions.Wait(1).size(), 1u);
  ASSERT_TRUE(problems.Write(ProblemMessage(problem, 1)));
  // Wait for tick 1's answer itself: on a loaded host an answer to one of
  // the re-sent problems 0 could still be on its way (an ASan CI run, 2026-12-25).
  std::vector<msg::ContactSolution> got;
  ASSERT_TRUE(WaitFor([&] {
    got = solutions.Wait(0, 0.0);
    return !got.empty() && got.back().header().tick() == 1u;
  }, 5.0)) << "tick 1 was not answered";
  EXPECT_EQ(std::count_if(got.begin(), got.end(),
                          [](const msg::ContactSolution& m) { return m.header().tick() == 1u; }),
            1)
      << "tick 1 answered more than once";
  const msg::ContactSolution& s = got.back();
  EXPECT_EQ(s.header().instance()[static_cast<std::size_t>(bus::Stage::kEstimator)], kUpstream);

  contact::Phase1Workspace workspace(msg::MAX_DOF, msg::MAX_CONTACTS);
  contact::Phase1Result expected;
  contact::Phase1Solver::Solve(problem, Phase1Cold(), workspace, expected);
  ASSERT_EQ(expected.status, contact::PhaseStatus::kSolved);
  EXPECT_EQ(s.status(), static_cast<std::uint32_t>(expected.status));
  ASSERT_EQ(static_cast<Index>(s.nq()), expected.x.size());
  for (Index j = 0; j < expected.x.size(); ++j) EXPECT_DOUBLE_EQ(s.x()[j], expected.x[j]) << j;
  EXPECT_DOUBLE_EQ(s.objective(), expected.objective);
}

TEST(Phase1Node, ProblemTheEstimatorMarkedBadIsAnsweredAsBadInput) {
  bus::Bus node_bus(On("phase1")), peer(On("estimator"));
  Phase1Node node(node_bus, NodeOn("phase1"), Phase1Cold());
  auto problems = peer.MakeWriter<msg::ContactProblem>();
  Solutions solutions(peer, bus::kPhase1Topic);
  ASSERT_TRUE(WaitFor(
      [&] { return problems.matched() >= 1 && node.out().downstream() >= 1 && solutions.Matched(); },
      10.0));
  msg::ContactProblem bad = ProblemMessage(Problem(4), 0);
  bad.status(1);  // EstimateStatus::kBadState
  for (int i = 0; i < 100 && solutions.Wait(1, 0.05).empty(); ++i) {
    Stamp(bad.header(), 0, bus::Stage::kEstimator);
    ASSERT_TRUE(problems.Write(bad));
  }
  const auto got = solutions.Wait(1);
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got[0].status(), static_cast<std::uint32_t>(contact::PhaseStatus::kBadInput));
  EXPECT_GE(node.report().counters().rejected.load(), 1u);
  EXPECT_EQ(node.report().counters().failures.load(), 0u) << "the input's fault, not ours";
}

/// Phase II's node, and the test's participant as the estimator and Phase I.
struct Phase2Rig {
  bus::Bus node_bus{On("phase2")}, peer{On("chain")};
  Phase2Node node{node_bus, NodeOn("phase2"), Phase2Cold()};
  bus::Writer<msg::ContactProblem> problems = peer.MakeWriter<msg::ContactProblem>();
  bus::Writer<msg::ContactSolution> phase1 = peer.MakeWriter<msg::ContactSolution>(bus::kPhase1Topic);
  Solutions solutions{peer, bus::kPhase2Topic};
  ~Phase2Rig() { peer.Stop(); }

  bool Matched() {
    return WaitFor([&] {
      return problems.matched() >= 1 && phase1.matched() >= 1 && node.out().downstream() >= 1 &&
             solutions.Matched();
    }, 10.0);
  }
  /// Phase I's result `p1` as tick `tick`'s solution, written.
  bool WritePhase1(const contact::Phase1Result& p1, std::uint64_t tick) {
    msg::ContactSolution m;
    bus::ToMessage(p1, m);
    Stamp(m.header(), tick, bus::Stage::kPhase1);
    return phase1.Write(m);
  }
};

TEST(Phase2Node, PairsTheProblemAndPhaseOnesSolutionOfATickInEitherOrder) {
  Phase2Rig rig;
  ASSERT_TRUE(rig.Matched());
  Phase2Node& node = rig.node;
  bus::Writer<msg::ContactProblem>& problems = rig.problems;
  Solutions& solutions = rig.solutions;
  const contact::ContactProblem problem = Problem(5);
  contact::Phase1Workspace w1(msg::MAX_DOF, msg::MAX_CONTACTS);
  contact::Phase1Result p1;
  contact::Phase1Solver::Solve(problem, Phase1Cold(), w1, p1);
  ASSERT_EQ(p1.status, contact::PhaseStatus::kSolved);
  auto write_phase1 = [&](std::uint64_t tick) { return rig.WritePhase1(p1, tick); };
  // Tick 0 until answered (problem first), then tick 1 with Phase I's first.
  for (std::uint64_t i = 0; i < 100 && solutions.Wait(1, 0.05).empty(); ++i) {
    ASSERT_TRUE(problems.Write(ProblemMessage(problem, 0)));
    ASSERT_TRUE(write_phase1(0));
  }
  const std::size_t before = solutions.Wait(1).size();
  ASSERT_GE(before, 1u);
  const std::uint64_t inputs = node.report().counters().inputs.load();
  ASSERT_TRUE(write_phase1(1));
  ASSERT_TRUE(WaitFor([&] { return node.report().counters().inputs.load() > inputs; }, 5.0));
  EXPECT_EQ(solutions.Wait(before + 1, 0.2).size(), before) << "solved with one input of two";
  ASSERT_TRUE(problems.Write(ProblemMessage(problem, 1)));
  const auto got = solutions.Wait(before + 1);
  ASSERT_EQ(got.size(), before + 1);
  const msg::ContactSolution& s = got.back();
  EXPECT_EQ(s.header().tick(), 1u);

  contact::Phase2Workspace w2(msg::MAX_DOF, msg::MAX_CONTACTS);
  contact::Phase2Result expected;
  contact::Phase2Solver::Solve(problem, p1, Phase2Cold(), w2, expected);
  ASSERT_EQ(expected.status, contact::PhaseStatus::kSolved);
  EXPECT_EQ(s.status(), static_cast<std::uint32_t>(expected.status));
  for (Index j = 0; j < expected.x.size(); ++j) EXPECT_DOUBLE_EQ(s.x()[j], expected.x[j]) << j;
}

TEST(Phase2Node, InputsOfDifferentTicksAreNotMixedButCountedMismatched) {
  Phase2Rig rig;
  ASSERT_TRUE(rig.Matched());
  Phase2Node& node = rig.node;
  bus::Writer<msg::ContactProblem>& problems = rig.problems;
  Solutions& solutions = rig.solutions;
  const contact::ContactProblem problem = Problem(6);
  contact::Phase1Workspace w1(msg::MAX_DOF, msg::MAX_CONTACTS);
  contact::Phase1Result p1;
  contact::Phase1Solver::Solve(problem, Phase1Cold(), w1, p1);
  auto write_phase1 = [&](std::uint64_t tick) { return rig.WritePhase1(p1, tick); };
  for (std::uint64_t i = 0; i < 100 && solutions.Wait(1, 0.05).empty(); ++i) {
    ASSERT_TRUE(problems.Write(ProblemMessage(problem, 0)));
    ASSERT_TRUE(write_phase1(0));
  }
  ASSERT_GE(solutions.Wait(1).size(), 1u);
  const std::uint64_t mismatched = node.report().counters().mismatched.load();
  const std::uint64_t inputs = node.report().counters().inputs.load();
  ASSERT_TRUE(problems.Write(ProblemMessage(problem, 2)));  // its Phase I solution never comes
  ASSERT_TRUE(WaitFor([&] { return node.report().counters().inputs.load() > inputs; }, 5.0));
  ASSERT_TRUE(write_phase1(3));  // overtakes problem 2
  ASSERT_TRUE(WaitFor([&] { return node.report().counters().mismatched.load() > mismatched; }, 5.0))
      << node.report().Json();
  ASSERT_TRUE(problems.Write(ProblemMessage(problem, 3)));
  // The first answer after tick 0's (on a loaded host a re-sent problem 0
  // may still be answered after the loop above).
  std::vector<msg::ContactSolution> got;
  ASSERT_TRUE(WaitFor([&] {
    got = solutions.Wait(0, 0.0);
    return !got.empty() && got.back().header().tick() > 0;
  }, 5.0)) << "nothing answered after tick 0";
  EXPECT_EQ(got.back().header().tick(), 3u) << "tick 2's problem was solved with tick 3's Phase I";
  EXPECT_EQ(std::count_if(got.begin(), got.end(),
                          [](const msg::ContactSolution& m) { return m.header().tick() > 0; }),
            1);
}

}  // namespace
}  // namespace stance::nodes
