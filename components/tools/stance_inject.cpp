// stance-inject: fault injection into a running set. A rogue writer on one
// control topic, with an ownership strength above the stages' (so it owns the
// topic while it writes), publishes hostile samples: non-finite numbers,
// sizes beyond the arrays, impossible physics, ticks from the past and the far
// future, bursts. What a stage must survive (issue 18, item 3): no crash, no
// NaN published, actuation safe at once and normal again when the rogue stops.
//
// It first takes one real sample of the topic as its template, then follows
// the set's tick: for each robot state k (each joint command k - 1, for the
// robot-state topic itself) it writes the template with tick k, altered as
// --kind says. The real writer's sample of that tick is not delivered while
// the rogue owns the topic (exclusive ownership).
//
// Exit: 0 injected, 1 no template or no tick within --wait, 2 bad flags or a
// kind that does not apply to the topic, 3 DDS setup failed.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/node.hpp"

namespace {

using namespace stance;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kFarFuture = 1000000000000ull;  // 10¹²

enum class Kind { kNaN, kInf, kOversize, kAsymmetric, kIndefinite, kMu, kHuge, kPast, kFuture, kBurst };
const std::map<std::string, Kind>& KindNames() {
  static const std::map<std::string, Kind> k = {
      {"nan", Kind::kNaN},           {"inf", Kind::kInf},   {"oversize", Kind::kOversize},
      {"asymmetric", Kind::kAsymmetric}, {"indefinite", Kind::kIndefinite}, {"mu", Kind::kMu},
      {"huge", Kind::kHuge},         {"past", Kind::kPast}, {"future", Kind::kFuture},
      {"burst", Kind::kBurst}};
  return k;
}
const char* Name(Kind kind) {
  for (const auto& [name, k] : KindNames()) {
    if (k == kind) return name.c_str();
  }
  return "?";
}
/// Kinds that only a contact problem has a field for.
bool ProblemOnly(Kind k) { return k == Kind::kAsymmetric || k == Kind::kIndefinite || k == Kind::kMu; }

/// Alters `m` (a template with its tick set) as `kind` says; returns the tick to send.
std::uint64_t Alter(msg::RobotState& m, Kind kind, std::uint64_t tick) {
  if (kind == Kind::kNaN) m.q()[0] = kNaN;
  if (kind == Kind::kInf) m.v()[0] = kInf;
  if (kind == Kind::kOversize) m.nq(1000);
  if (kind == Kind::kHuge) m.p_WB()[2] = 1e300;
  return tick;
}
std::uint64_t Alter(msg::ContactProblem& m, Kind kind, std::uint64_t tick) {
  const std::size_t nv = m.nv();
  if (kind == Kind::kNaN) m.M()[0] = kNaN;
  if (kind == Kind::kInf) m.N()[0] = kInf;
  if (kind == Kind::kOversize) m.nv(1000000);
  if (kind == Kind::kAsymmetric && nv > 1) m.M()[1] += 1.0;
  if (kind == Kind::kIndefinite) {
    for (std::size_t i = 0; i < nv; ++i) m.M()[i * nv + i] = -m.M()[i * nv + i];
  }
  if (kind == Kind::kMu && m.n_contacts() > 0) m.mu()[0] = -0.5;
  if (kind == Kind::kHuge) m.f()[2] = 1e300;
  return tick;
}
std::uint64_t Alter(msg::ContactSolution& m, Kind kind, std::uint64_t tick) {
  if (kind == Kind::kNaN) m.x()[0] = kNaN;
  if (kind == Kind::kInf) m.z()[0] = kInf;
  if (kind == Kind::kOversize) m.nq(1000);
  if (kind == Kind::kHuge) m.x()[0] = 1e6;  // beyond any joint's limit: actuation clamps
  return tick;
}
std::uint64_t Alter(msg::JointCommand& m, Kind kind, std::uint64_t tick) {
  if (kind == Kind::kNaN) m.tau()[0] = kNaN;
  if (kind == Kind::kInf) m.tau()[0] = kInf;
  if (kind == Kind::kOversize) m.nq(1000);
  if (kind == Kind::kHuge) m.tau()[0] = 1e6;
  return tick;
}

struct Options {
  std::string topic;
  std::vector<std::string> kinds;
  double seconds = 1.0, after = 0.0, wait = 10.0;
  int burst = 5;  ///< samples per tick for --kind burst (5 a tick: 5000/s at 1 kHz)
};

/// The rogue for message type Msg on `topic`, which stage `stage` writes.
template <class Msg>
int Inject(bus::Bus& dds, const bus::NodeOptions& node, const Options& o, bus::Stage stage,
           const std::vector<Kind>& kinds) {
  std::mutex mutex;
  Msg tmpl;
  bool have_template = false;
  auto copy = dds.MakeReader<Msg>(
      [&](const Msg& m, std::int64_t) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!have_template) tmpl = m;
        have_template = true;
      },
      o.topic);
  // The tick source: robot states (joint commands for the robot-state topic).
  std::atomic<std::uint64_t> tick{0};
  std::atomic<std::uint64_t> ticks_seen{0};
  const bool state_topic = o.topic == bus::TopicOf<msg::RobotState>::kDefaultTopic;
  bus::Reader<msg::RobotState> states;
  bus::Reader<msg::JointCommand> commands;
  if (state_topic) {
    commands = dds.MakeReader<msg::JointCommand>([&](const msg::JointCommand& m, std::int64_t) {
      tick.store(m.header().tick() + 1);
      ticks_seen.fetch_add(1);
    });
  } else {
    states = dds.MakeReader<msg::RobotState>([&](const msg::RobotState& m, std::int64_t) {
      tick.store(m.header().tick());
      ticks_seen.fetch_add(1);
    });
  }
  const auto until = [&](double seconds, const auto& done) {
    const std::int64_t end = bus::NowNs() + static_cast<std::int64_t>(seconds * 1e9);
    while (!done() && bus::NowNs() < end) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return done();
  };
  if (!until(o.wait, [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return have_template && ticks_seen.load() > 0;
      })) {
    bus::Log(bus::LogLevel::kError, "no sample on %s (or no tick) within %.1f s", o.topic.c_str(),
             o.wait);
    dds.Stop();  // the callbacks use this frame's variables
    return bus::kExitFailure;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(o.after));

  bus::Writer<Msg> rogue = dds.MakeWriter<Msg>(o.topic, node.strength);
  bus::Log(bus::LogLevel::kInfo, "injecting on %s for %.2f s, strength %d, kinds:", o.topic.c_str(),
           o.seconds, node.strength);
  std::map<std::string, long> written;
  std::uint64_t last = ~0ull;
  std::size_t next_kind = 0;
  const std::int64_t end = bus::NowNs() + static_cast<std::int64_t>(o.seconds * 1e9);
  while (bus::NowNs() < end) {
    const std::uint64_t k = tick.load();
    if (k == last) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      continue;
    }
    last = k;
    const Kind kind = kinds[next_kind++ % kinds.size()];
    const int copies = kind == Kind::kBurst ? o.burst : 1;
    for (int c = 0; c < copies; ++c) {
      Msg m;
      {
        std::lock_guard<std::mutex> lock(mutex);
        m = tmpl;
      }
      std::uint64_t t = Alter(m, kind, k);
      if (kind == Kind::kPast) t = k > 500 ? k - 500 : 0;
      if (kind == Kind::kFuture) t = kFarFuture + k;
      m.header().tick(t);
      bus::StampReceived(m.header(), stage, bus::NowNs(), static_cast<std::uint32_t>(node.strength));
      bus::StampPublished(m.header(), stage);
      if (rogue.Write(m)) ++written[Name(kind)];
    }
  }
  dds.Stop();  // the callbacks use this frame's variables
  std::string counts;
  for (const auto& [name, n] : written) counts += " " + name + " " + std::to_string(n);
  std::printf("{\"topic\": \"%s\", \"strength\": %d, \"written\":{", o.topic.c_str(), node.strength);
  bool first = true;
  for (const auto& [name, n] : written) {
    std::printf("%s\"%s\": %ld", first ? "" : ", ", name.c_str(), n);
    first = false;
  }
  std::printf("}}\n");
  bus::Log(bus::LogLevel::kInfo, "done:%s", counts.c_str());
  return bus::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "stance-inject: fault injection into a running set. A rogue writer with a high ownership\n"
      "strength publishes hostile samples on one control topic (a real sample as template, the\n"
      "set's tick), then stops; docs/observe.md, \"Fault injection\"."};
  bus::NodeOptions node;
  node.strength = 1000000;
  bus::AddNodeOptions(app, node);
  Options o;
  app.add_option("--topic", o.topic,
                 "stance/robot_state, stance/contact_problem, stance/phase1_solution, "
                 "stance/phase2_solution or stance/joint_command (or without 'stance/')")
      ->required();
  std::string kind_help =
      "What to send, one or more (cycled, one per tick): nan, inf (in a float field), oversize "
      "(a size beyond the arrays), huge (1e300 or 1e6 N·m), past (500 ticks old), future "
      "(10¹² ahead), burst (--burst copies a tick), and for contact_problem also asymmetric "
      "(M), indefinite (M), mu (< 0)";
  app.add_option("--kind", o.kinds, kind_help)->required()->check(CLI::IsMember(KindNames()));
  app.add_option("--seconds", o.seconds, "How long to inject [s]")->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--after", o.after, "Wait this long after the template before injecting [s]")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_option("--wait", o.wait, "Give up when no template and tick came within this [s]")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--burst", o.burst, "Copies a tick for --kind burst")->check(stance::cli::Positive())
      ->capture_default_str();
  return bus::RunNode(app, argc, argv, node, "inject", [&]() -> int {
    if (o.topic.rfind("stance/", 0) != 0) o.topic = "stance/" + o.topic;
    std::vector<Kind> kinds;
    for (const std::string& k : o.kinds) kinds.push_back(KindNames().at(k));
    const bool problem = o.topic == bus::TopicOf<msg::ContactProblem>::kDefaultTopic;
    for (const Kind k : kinds) {
      if (ProblemOnly(k) && !problem) {
        throw bus::InputError(std::string("--kind ") + Name(k) + ": only for stance/contact_problem");
      }
    }
    bus::BusOptions bo = node.bus;
    bo.name = "stance/inject";
    bus::Bus dds(bo);
    if (o.topic == bus::TopicOf<msg::RobotState>::kDefaultTopic) {
      return Inject<msg::RobotState>(dds, node, o, bus::Stage::kSimulator, kinds);
    }
    if (problem) return Inject<msg::ContactProblem>(dds, node, o, bus::Stage::kEstimator, kinds);
    if (o.topic == bus::kPhase1Topic) {
      return Inject<msg::ContactSolution>(dds, node, o, bus::Stage::kPhase1, kinds);
    }
    if (o.topic == bus::kPhase2Topic) {
      return Inject<msg::ContactSolution>(dds, node, o, bus::Stage::kPhase2, kinds);
    }
    if (o.topic == bus::TopicOf<msg::JointCommand>::kDefaultTopic) {
      return Inject<msg::JointCommand>(dds, node, o, bus::Stage::kActuation, kinds);
    }
    throw bus::InputError("--topic " + o.topic + ": not a control topic");
  });
}
