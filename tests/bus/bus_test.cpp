// Bus over real Fast DDS in one process (shared memory, own domain) with the
// default QoS: the profiles load, a second profiles file is refused, samples
// arrive intact, and the stronger writer owns a topic. The failover QoS has
// its own binary (bus_failover_test.cpp): Fast DDS keeps profiles
// process-wide, so one process uses one profiles file.
#include "stance/bus/bus.hpp"

#include <gtest/gtest.h>

#include <fastdds/dds/log/Log.hpp>

#include "stance/bus/convert.hpp"
#include "stance/bus/handoff.hpp"
#include "stance/bus/motion_command_input.hpp"
#include "stance/bus/node.hpp"

#include "bus_test_support.hpp"
#include "clean_shm.hpp"
#include "test_domain.hpp"

#include <atomic>
#include <chrono>
#include <limits>
#include <mutex>
#include <string>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace stance::bus {
namespace {

const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);

}  // namespace

namespace testing {
const int kTestDomain = stance::testing::TestDomain(31);  // STANCE_TEST_DOMAIN_BASE shifts it
}  // namespace testing

namespace {
using testing::Options;
using testing::TwoWriters;
using testing::KnowsWriters;
using testing::WaitFor;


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

TEST(Bus, ASecondProfilesFileInTheSameProcessIsRefusedAndNamed) {
  Bus first(Options("first"));  // the default file
  try {
    Bus second(Options("second", STANCE_SOURCE_DIR "/deploy/qos/stance_failover.xml"));
    FAIL() << "expected BusError";
  } catch (const BusError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("stance_failover.xml"), std::string::npos) << what;
    EXPECT_NE(what.find("stance_profiles.xml"), std::string::npos) << what;
  }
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
  ASSERT_TRUE(WaitFor([&] { return writer.matched() > 0 && KnowsWriters(reader); }, 10.0)) << "no match";
  msg::RobotState s;
  BeginTick(s.header(), 42, 0.042);
  s.q()[3] = 1.5;
  ASSERT_TRUE(writer.Write(s));
  ASSERT_TRUE(WaitFor([&] { return got.load() > 0; }, 5.0));
  EXPECT_EQ(tick.load(), 42u);
  EXPECT_EQ(q3.load(), 1.5);
  EXPECT_EQ(reader.counters().samples.load(), 1u);
  EXPECT_TRUE(WaitFor([&] { return reader.counters().matched_writers.load() == 1; }, 5.0))
      << "the reader does not count its matched writer";
  EXPECT_EQ(reader.counters().most_matched_writers.load(), 1);
}

TEST(StageOutput, StampsWritesCountsAndTimesEachOutputAndResendsTheLast) {
  Bus pub(Options("pub")), sub(Options("sub"));
  std::mutex mutex;
  std::vector<msg::TickHeader> got;
  auto reader = sub.MakeReader<msg::ContactSolution>(
      [&](const msg::ContactSolution& s, std::int64_t) {
        std::lock_guard<std::mutex> lock(mutex);
        got.push_back(s.header());
      },
      kPhase2Topic);
  NodeOptions opt;
  opt.bus = Options("pub");
  opt.strength = 7;
  StageReporter report(pub, Stage::kPhase2, opt);
  StageOutput<msg::ContactSolution> out(pub, report, kPhase2Topic, Stage::kPhase2, opt);
  EXPECT_FALSE(out.again().enabled());
  ASSERT_TRUE(WaitFor([&] { return out.downstream() > 0 && KnowsWriters(reader); }, 10.0)) << "no match";
  const auto phase1 = static_cast<std::size_t>(Stage::kPhase1);
  const auto phase2 = static_cast<std::size_t>(Stage::kPhase2);
  msg::TickHeader in;
  BeginTick(in, 42, 0.042);
  in.published_ns()[phase1] = 5;
  const std::int64_t taken = NowNs();
  msg::ContactSolution& m = out.Begin(in, taken);
  EXPECT_EQ(&m, &out.message());
  EXPECT_EQ(report.counters().last_tick.load(), 42u);
  m.nq(12);
  out.Publish();
  ASSERT_TRUE(WaitFor([&] { std::lock_guard<std::mutex> l(mutex); return got.size() == 1; }, 5.0));
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(got[0].tick(), 42u);
    EXPECT_EQ(got[0].published_ns()[phase1], 5) << "the input's stamps are kept";
    EXPECT_EQ(got[0].received_ns()[phase2], taken);
    EXPECT_EQ(got[0].instance()[phase2], 7u);
    EXPECT_GE(got[0].published_ns()[phase2], taken);
  }
  EXPECT_EQ(report.counters().outputs.load(), 1u);
  EXPECT_NE(report.Json().find("\"window_ticks\":1"), std::string::npos) << report.Json();
  // The same output again (actuation's answer to a repeated state): a fresh
  // publish stamp, counted as an output, no compute time.
  out.Resend();
  ASSERT_TRUE(WaitFor([&] { std::lock_guard<std::mutex> l(mutex); return got.size() == 2; }, 5.0));
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(got[1].tick(), 42u);
    EXPECT_GT(got[1].published_ns()[phase2], got[0].published_ns()[phase2]);
    EXPECT_EQ(got[1].received_ns()[phase2], taken);
  }
  EXPECT_EQ(report.counters().outputs.load(), 2u);
  EXPECT_NE(report.Json().find("\"window_ticks\":1"), std::string::npos) << report.Json();
}

TEST(Handoff, AnOutputHandsItsSamplesToThisProcesssReadersOnItsThreadAndTheyDropTheDdsCopies) {
  Bus pub(Options("pub")), sub(Options("sub")), other(Options("other"));
  struct Got {
    std::uint64_t tick;
    std::uint32_t instance;
    std::thread::id thread;
  };
  std::mutex mutex;
  std::vector<Got> got;
  const auto phase2 = static_cast<std::size_t>(Stage::kPhase2);
  auto reader = sub.MakeReader<msg::ContactSolution>(
      [&](const msg::ContactSolution& s, std::int64_t) {
        std::lock_guard<std::mutex> lock(mutex);
        got.push_back({s.header().tick(), s.header().instance()[phase2], std::this_thread::get_id()});
      },
      kPhase2Topic);
  auto count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return got.size();
  };
  NodeOptions opt;
  opt.bus = Options("pub");
  opt.strength = 7;
  opt.handoff = std::make_shared<Handoff>();
  opt.handoff->AddInput(kPhase2Topic, reader, "sub");
  StageReporter report(pub, Stage::kPhase2, opt);
  StageOutput<msg::ContactSolution> out(pub, report, kPhase2Topic, Stage::kPhase2, opt);
  EXPECT_EQ(out.handed_to(), 1u);
  ASSERT_TRUE(WaitFor([&] { return out.downstream() > 0 && KnowsWriters(reader); }, 10.0)) << "no match";

  // Only the reader in this process reads the topic: handed over, not
  // written (Fast DDS delivers a write to a reader of the same process
  // within write(), so a copy would have been skipped by now).
  msg::TickHeader in;
  BeginTick(in, 42, 0.042);
  out.Begin(in, NowNs());
  out.Publish();
  ASSERT_EQ(count(), 1u) << "handed over before Publish() returned";
  EXPECT_EQ(got[0].tick, 42u);
  EXPECT_EQ(got[0].thread, std::this_thread::get_id()) << "on the writer's thread";
  EXPECT_EQ(reader.counters().samples.load(), 1u);
  EXPECT_EQ(reader.counters().handed.load(), 1u);
  EXPECT_EQ(reader.counters().copies_skipped.load(), 0u) << "written although nobody else reads it";
  EXPECT_EQ(report.counters().outputs.load(), 1u);

  // An observer joins (stance-spy, a recording, a stage elsewhere): written
  // too; the reader here drops DDS's copy.
  std::atomic<int> observed{0};
  auto observer = other.MakeReader<msg::ContactSolution>(
      [&](const msg::ContactSolution& s, std::int64_t) {
        if (s.header().tick() == 43) ++observed;
      },
      kPhase2Topic);
  ASSERT_TRUE(WaitFor([&] { return out.downstream() > 1 && KnowsWriters(observer); }, 10.0)) << "no match";
  BeginTick(in, 43, 0.043);
  out.Begin(in, NowNs());
  out.Publish();
  ASSERT_EQ(count(), 2u);
  ASSERT_TRUE(WaitFor([&] { return observed.load() == 1; }, 5.0)) << "the observer got nothing";
  ASSERT_TRUE(WaitFor([&] { return reader.counters().copies_skipped.load() == 1; }, 5.0))
      << "DDS's copy of the sample never came";
  EXPECT_EQ(count(), 2u) << "DDS's copy was taken too";
  EXPECT_EQ(reader.counters().samples.load(), 2u);
  EXPECT_EQ(report.counters().outputs.load(), 2u);

  // Another writer's samples (a stronger instance elsewhere) still come over DDS.
  auto stronger = other.MakeWriter<msg::ContactSolution>(kPhase2Topic, 20);
  ASSERT_TRUE(WaitFor([&] { return stronger.matched() > 1 && KnowsWriters(reader, 2); }, 10.0)) << "no match";
  msg::ContactSolution s;
  BeginTick(s.header(), 44, 0.044);
  s.header().instance()[phase2] = 20;
  ASSERT_TRUE(stronger.Write(s));
  ASSERT_TRUE(WaitFor([&] { return count() == 3; }, 5.0)) << "the other writer's sample was dropped";
  EXPECT_EQ(got[2].tick, 44u);
  EXPECT_EQ(got[2].instance, 20u);
  EXPECT_EQ(reader.counters().handed.load(), 2u);

  // Once the reader's bus stopped, nothing is handed over.
  sub.Stop();
  BeginTick(in, 45, 0.045);
  out.Begin(in, NowNs());
  out.Publish();
  EXPECT_EQ(count(), 3u);
  EXPECT_EQ(reader.counters().handed.load(), 2u);
}

TEST(Handoff, AnOutputMadeBeforeTheReaderIsNotLinked) {
  Bus pub(Options("pub")), sub(Options("sub"));
  std::atomic<int> got{0};
  NodeOptions opt;
  opt.bus = Options("pub");
  opt.handoff = std::make_shared<Handoff>();
  StageReporter report(pub, Stage::kPhase2, opt);
  StageOutput<msg::ContactSolution> out(pub, report, kPhase2Topic, Stage::kPhase2, opt);
  auto reader = sub.MakeReader<msg::ContactSolution>(
      [&](const msg::ContactSolution&, std::int64_t) { ++got; }, kPhase2Topic);
  opt.handoff->AddInput(kPhase2Topic, reader, "sub");
  ASSERT_TRUE(WaitFor([&] { return out.downstream() > 0 && KnowsWriters(reader); }, 10.0)) << "no match";
  msg::TickHeader in;
  BeginTick(in, 1, 0.001);
  out.Begin(in, NowNs());
  out.Publish();
  ASSERT_TRUE(WaitFor([&] { return got.load() == 1; }, 5.0)) << "DDS did not deliver it";
  EXPECT_EQ(out.handed_to(), 0u);
  EXPECT_EQ(reader.counters().handed.load(), 0u);
  EXPECT_EQ(reader.counters().copies_skipped.load(), 0u);
}

TEST(Handoff, ALaterInputOfATopicTakesItsSamplesFromTheFirstInputsReaderAfterIt) {
  Bus first(Options("first")), later(Options("later")), writer_bus(Options("writer"));
  std::mutex mutex;
  std::vector<std::pair<std::string, std::thread::id>> calls;
  auto note = [&](const char* who) {
    std::lock_guard<std::mutex> lock(mutex);
    calls.emplace_back(who, std::this_thread::get_id());
  };
  auto count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return calls.size();
  };
  Handoff handoff;
  std::string stage;
  EXPECT_EQ(handoff.FeederOf<msg::RobotState>(TopicOf<msg::RobotState>::kDefaultTopic, &stage), nullptr);
  auto reader = first.MakeReader<msg::RobotState>([&](const msg::RobotState&, std::int64_t) { note("first"); });
  handoff.AddInput(TopicOf<msg::RobotState>::kDefaultTopic, reader, "actuation");
  auto feeder = handoff.FeederOf<msg::RobotState>(TopicOf<msg::RobotState>::kDefaultTopic, &stage);
  ASSERT_NE(feeder, nullptr);
  EXPECT_EQ(stage, "actuation");
  auto fed = later.MakeLocalReader<msg::RobotState>([&](const msg::RobotState&, std::int64_t) { note("later"); });
  feeder->Feed(fed);
  handoff.AddInput(TopicOf<msg::RobotState>::kDefaultTopic, fed, "estimator", false);
  EXPECT_EQ(handoff.FeederOf<msg::RobotState>(TopicOf<msg::RobotState>::kDefaultTopic, &stage)->id(),
            reader.id())
      << "a reader without DDS feeds nobody";

  auto w = writer_bus.MakeWriter<msg::RobotState>();
  ASSERT_TRUE(WaitFor([&] { return w.matched() == 1 && reader.counters().matched_writers.load() == 1; }, 10.0))
      << "no match (or the fed reader matched)";
  msg::RobotState state;
  BeginTick(state.header(), 3, 0.003);
  ASSERT_TRUE(w.Write(state));
  ASSERT_TRUE(WaitFor([&] { return count() == 2; }, 5.0));
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(calls[0].first, "first");
    EXPECT_EQ(calls[1].first, "later");
    EXPECT_EQ(calls[0].second, calls[1].second) << "on the first reader's thread";
  }
  EXPECT_EQ(fed.counters().samples.load(), 1u);
  EXPECT_EQ(fed.counters().handed.load(), 1u);
  EXPECT_EQ(reader.counters().handed.load(), 0u);

  // The later input's bus stopped: the first still takes its samples.
  later.Stop();
  BeginTick(state.header(), 4, 0.004);
  ASSERT_TRUE(w.Write(state));
  ASSERT_TRUE(WaitFor([&] { return reader.counters().samples.load() == 2; }, 5.0));
  EXPECT_EQ(count(), 3u);
  EXPECT_EQ(fed.counters().samples.load(), 1u);

  for (int i = 1; i < Reader<msg::RobotState>::kMaxFed; ++i) reader.Feed(later.MakeLocalReader<msg::RobotState>({}));
  EXPECT_THROW(reader.Feed(fed), BusError);
}

TEST(Bus, FastDdsOwnLogGoesToStderrNotStdout) {
  // stdout is the programs' data (stance-spy's JSON lines): a Fast DDS error
  // line among them broke a reader of them (integration.security_capture).
  Bus bus(Options("logger"));
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  EPROSIMA_LOG_ERROR(SECURITY, "stance test: an error of Fast DDS");
  eprosima::fastdds::dds::Log::Flush();
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.find("stance test"), std::string::npos) << out;
  EXPECT_NE(err.find("stance test: an error of Fast DDS"), std::string::npos) << err;
}

TEST(Bus, ANewParticipantSkipsTheSharedMemoryPortsADeadOneLeft) {
  // A killed participant's port files stay in /dev/shm; taking its id would
  // make Fast DDS 2.9.1 reset those ports under live writers that still use
  // them. Here ids 0 and 1 of the test domain look dead: their files exist.
  std::vector<std::string> dead;
  for (int id : {0, 1}) {
    for (int offset : {10, 11}) {
      const int port = 7400 + 250 * testing::kTestDomain + offset + 2 * id;
      dead.push_back("/dev/shm/fastrtps_port" + std::to_string(port));
      std::FILE* f = std::fopen(dead.back().c_str(), "w");
      ASSERT_NE(f, nullptr) << dead.back();
      std::fclose(f);
    }
  }
  {
    Bus first(Options("first"));
    Bus second(Options("second"));
    EXPECT_GE(first.participant_id(), 2) << "not a dead participant's id";
    EXPECT_GT(second.participant_id(), first.participant_id()) << "nor the first's";
  }
  for (const std::string& file : dead) std::remove(file.c_str());
}

TEST(Bus, FastDdsWarningsAreLoggedAsPlainText) {
  // A shared-memory port found broken is a warning in Fast DDS 2.9.1, hidden
  // at its default verbosity; the stages' logs are grepped, so no colours.
  Bus bus(Options("logger"));
  ::testing::internal::CaptureStderr();
  EPROSIMA_LOG_WARNING(RTPS_TRANSPORT_SHM, "stance test: a warning of Fast DDS");
  eprosima::fastdds::dds::Log::Flush();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("[RTPS_TRANSPORT_SHM Warning] stance test: a warning of Fast DDS"),
            std::string::npos) << err;
  EXPECT_EQ(err.find('\033'), std::string::npos) << "an ANSI escape: " << err;
}

TEST(Bus, FastDdsWarningAtTheTicksRateIsLeftOut) {
  Bus bus(Options("logger"));
  ::testing::internal::CaptureStderr();
  EPROSIMA_LOG_WARNING(SECURITY_CRYPTO, "No key material yet");
  EPROSIMA_LOG_WARNING(SECURITY_CRYPTO, "stance test: after it");
  EPROSIMA_LOG_ERROR(SECURITY_CRYPTO, "stance test: an error");
  eprosima::fastdds::dds::Log::Flush();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("No key material yet"), std::string::npos) << err;
  EXPECT_NE(err.find("stance test: after it"), std::string::npos) << err;
  EXPECT_NE(err.find("stance test: an error"), std::string::npos) << err;
}

TEST(MotionCommandInput, HandsTheTickTheNewestValidCommandAndCountsTheRest) {
  Bus pub(Options("driver")), sub(Options("estimator"));
  MotionCommandInput walk(sub, true, 0.0), stand(sub, false, 0.0);
  auto writer = pub.MakeWriter<msg::MotionCommand>();
  ASSERT_TRUE(WaitFor([&] { return writer.matched() >= 2; }, 10.0)) << "no match";
  EXPECT_EQ(walk.Take(), nullptr);
  MotionCommand trot;
  trot.gait = Gait::kTrot;
  trot.forward_speed = 0.2;
  msg::MotionCommand m;
  ToMessage(trot, m);
  m.sequence_number(1);
  ASSERT_TRUE(writer.Write(m));
  const MotionCommand* taken = nullptr;
  ASSERT_TRUE(WaitFor([&] { return (taken = walk.Take()) != nullptr; }, 5.0));
  EXPECT_EQ(taken->gait, Gait::kTrot);
  EXPECT_EQ(taken->forward_speed, 0.2);
  EXPECT_EQ(walk.Take(), nullptr) << "nothing new: the command in force stays";
  // The standing stage's reader may match the writer later than the walking
  // one (seen under TSan): wait until it had command 1 too, so that command 2
  // does not replace it in the topic's last-sample history before it reads it.
  ASSERT_TRUE(WaitFor([&] { return stand.Counts().find("ignored 1") != std::string::npos; }, 5.0))
      << stand.Counts();
  m.forward_speed(std::numeric_limits<double>::quiet_NaN());
  m.sequence_number(2);
  ASSERT_TRUE(writer.Write(m));
  ASSERT_TRUE(WaitFor([&] { return walk.Counts().find("rejected 1") != std::string::npos; }, 5.0));
  EXPECT_EQ(walk.Take(), nullptr);
  EXPECT_EQ(walk.Counts(), "commands taken 1, rejected 1, ignored 0, timeouts 0");
  ASSERT_TRUE(WaitFor([&] { return stand.Counts().find("rejected 1") != std::string::npos; }, 5.0));
  EXPECT_EQ(stand.Counts(), "commands taken 0, rejected 1, ignored 1, timeouts 0");
  EXPECT_EQ(stand.Take(), nullptr);
}

TEST(Republisher, ResendsTheLastOutputOnceAfterTheDelayUnlessANewerOneFollowed) {
  Bus pub(Options("pub")), sub(Options("sub"));
  std::atomic<int> got{0}, repeats{0};
  std::atomic<std::uint64_t> last_tick{0};
  RepeatFilter filter(Stage::kActuation);
  std::mutex mutex;
  auto reader = sub.MakeReader<msg::JointCommand>([&](const msg::JointCommand& c, std::int64_t) {
    std::lock_guard<std::mutex> lock(mutex);
    if (filter.IsRepeat(c.header())) ++repeats;
    last_tick = c.header().tick();
    ++got;
  });
  auto writer = pub.MakeWriter<msg::JointCommand>();
  ASSERT_TRUE(WaitFor([&] { return writer.matched() > 0 && KnowsWriters(reader); }, 10.0)) << "no match";
  constexpr double kDelayMs = 20.0;
  Republisher<msg::JointCommand> again(writer, kDelayMs);
  ASSERT_TRUE(again.enabled());
  EXPECT_FALSE(Republisher<msg::JointCommand>(writer, 0.0).enabled());
  // Nothing sent yet: nothing to re-send, and no Sent() from now on can make
  // a re-send due before now + delay.
  std::int64_t before = NowNs();
  EXPECT_GE(again.Poll(), before + static_cast<std::int64_t>(kDelayMs * 1e6));
  EXPECT_EQ(again.count(), 0u);

  auto send = [&](std::uint64_t tick) {
    msg::JointCommand c;
    BeginTick(c.header(), tick, 0.0);
    StampPublished(c.header(), Stage::kActuation);
    ASSERT_TRUE(writer.Write(c));
    again.Sent(c);
  };
  // One output, then quiet: re-sent once, when due, as the same sample.
  before = NowNs();
  send(1);
  const std::int64_t due = again.Poll();
  EXPECT_GE(due, before + static_cast<std::int64_t>(kDelayMs * 1e6));
  EXPECT_EQ(again.count(), 0u) << "re-sent before it was due";
  while (NowNs() < due) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  again.Poll();
  EXPECT_EQ(again.count(), 1u);
  ASSERT_TRUE(WaitFor([&] { return got.load() == 2; }, 5.0)) << got.load();
  EXPECT_EQ(repeats.load(), 1) << "the re-send is not recognized as the same sample";
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  again.Poll();
  EXPECT_EQ(again.count(), 1u) << "re-sent more than once";
  // Two outputs in a row: only the newer one is re-sent.
  send(2);
  send(3);
  const std::int64_t due3 = again.Poll();
  while (NowNs() < due3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  again.Poll();
  EXPECT_EQ(again.count(), 2u);
  ASSERT_TRUE(WaitFor([&] { return got.load() == 5; }, 5.0)) << got.load();
  EXPECT_EQ(last_tick.load(), 3u);
  EXPECT_EQ(repeats.load(), 2);
}

TEST(Bus, DownstreamLeavesOutTheWatchReadersOfEveryParticipant) {
  // A standby's watch of its own output topic (a reader made with
  // on_owner_lost) is matched by every writer on the topic, the primary's
  // too, but it is not a downstream stage: "serving" must not count it.
  Bus pub(Options("pub")), sub(Options("sub"));
  Writer<msg::JointCommand> writer = pub.MakeWriter<msg::JointCommand>();
  const std::string topic = TopicOf<msg::JointCommand>::kDefaultTopic;
  auto ignore = [](const msg::JointCommand&, std::int64_t) {};
  sub.MakeReader<msg::JointCommand>(ignore);                   // downstream
  sub.MakeReader<msg::JointCommand>(ignore, topic, [] {});     // another participant's watch
  pub.MakeReader<msg::JointCommand>(ignore, topic, [] {});     // this participant's own watch
  ASSERT_TRUE(WaitFor([&] { return writer.matched() == 3; }, 10.0)) << "matched " << writer.matched();
  // Matching and the discovery that marks a watch come on different threads:
  // 10 s as for matching (a TSan build on a busy host took more than 2 s).
  EXPECT_TRUE(WaitFor([&] { return writer.downstream() == 1; }, 10.0))
      << "downstream " << writer.downstream() << " of " << writer.matched() << " matched";
  // A second downstream reader counts.
  Bus late(Options("late"));
  late.MakeReader<msg::JointCommand>(ignore);
  ASSERT_TRUE(WaitFor([&] { return writer.matched() == 4; }, 10.0)) << "matched " << writer.matched();
  EXPECT_TRUE(WaitFor([&] { return writer.downstream() == 2; }, 10.0))
      << "downstream " << writer.downstream();
}

TEST(Bus, WithDefaultQosTheStrongerWriterOwnsTheTopic) {
  TwoWriters rig("");
  ASSERT_TRUE(rig.Matched());
  std::atomic<int>& from_weak = rig.from_weak;
  std::atomic<int>& from_strong = rig.from_strong;
  auto& weak = rig.weak;
  auto& strong = rig.strong;
  auto& w = rig.w;
  auto& s = rig.s;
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
