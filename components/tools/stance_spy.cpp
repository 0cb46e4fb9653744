// stance-spy: look at a running component set from another process or host,
// record its topics, and replay a recording into a stage.
//
//   stance-spy [--domain D] [--transport shm|udp] [--qos FILE] COMMAND ...
//     topics   [--seconds S]                  participants, and the topics each writes and reads
//     echo     TOPIC [--count N] [--seconds S] samples as JSON lines
//     rates    [--seconds S] [--json]         samples per second per topic, each second
//     latency  [--window N] [--seconds S] [--json]
//                                             per-stage compute and per-hop latency (median,
//                                             p99, max over the last N commands), each second
//     record   --out FILE [--topic T]... [--seconds S] [--count N]
//     replay   FILE --expect TOPIC [--out FILE] [--timeout-ms MS]
//
// The readers use stance's QoS profiles (docs/topics.md), so the spy sees
// what the stages' readers get: the owner's samples with the default QoS,
// every instance's with the failover QoS (SHARED ownership; each stage then
// picks its owner, bus::OwnerArbiter). Replay is for a stage running
// on its own (another domain): the spy publishes the recorded inputs tick by
// tick with a high ownership strength, waits for the stage's output of the
// same tick and writes it, with the time it took, as JSON lines; two
// implementations replayed on one recording are compared by
// deploy/compare-replay. Exit codes: 0 ok, 1 runtime failure (replay: a
// tick not answered), 2 bad arguments or recording, 3 DDS setup.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/latency_window.hpp"
#include "stance/bus/msg_json.hpp"
#include "stance/bus/node.hpp"
#include "stance/bus/recording.hpp"
#include "stance/bus/stamps.hpp"

namespace {

using namespace stance;
using nlohmann::json;

template <class Msg>
struct Tag {
  using type = Msg;
};

/// Types that carry a TickHeader (the control topics).
template <class Msg>
constexpr bool kTicked =
    !std::is_same_v<Msg, msg::StageReport> && !std::is_same_v<Msg, msg::MotionCommand>;

const std::vector<std::string>& ControlTopics() {
  static const std::vector<std::string> kTopics = {
      bus::TopicOf<msg::RobotState>::kDefaultTopic, bus::TopicOf<msg::ContactProblem>::kDefaultTopic,
      bus::kPhase1Topic, bus::kPhase2Topic, bus::TopicOf<msg::JointCommand>::kDefaultTopic};
  return kTopics;
}
const std::vector<std::string>& AllTopics() {
  static const std::vector<std::string> kTopics = [] {
    std::vector<std::string> t = ControlTopics();
    t.push_back(bus::TopicOf<msg::StageReport>::kDefaultTopic);
    t.push_back(bus::TopicOf<msg::MotionCommand>::kDefaultTopic);
    return t;
  }();
  return kTopics;
}

/// Calls f(Tag<Msg>{}) with the type of `topic`; false for an unknown topic.
/// The stage that publishes a control topic (its stamps in TickHeader).
bus::Stage PublisherOf(const std::string& topic) {
  if (topic == bus::TopicOf<msg::ContactProblem>::kDefaultTopic) return bus::Stage::kEstimator;
  if (topic == bus::kPhase1Topic) return bus::Stage::kPhase1;
  if (topic == bus::kPhase2Topic) return bus::Stage::kPhase2;
  if (topic == bus::TopicOf<msg::JointCommand>::kDefaultTopic) return bus::Stage::kActuation;
  return bus::Stage::kSimulator;  // robot_state
}

template <class F>
bool WithTopic(const std::string& topic, F&& f) {
  if (topic == bus::TopicOf<msg::RobotState>::kDefaultTopic) {
    f(Tag<msg::RobotState>{});
  } else if (topic == bus::TopicOf<msg::ContactProblem>::kDefaultTopic) {
    f(Tag<msg::ContactProblem>{});
  } else if (topic == bus::kPhase1Topic || topic == bus::kPhase2Topic) {
    f(Tag<msg::ContactSolution>{});
  } else if (topic == bus::TopicOf<msg::JointCommand>::kDefaultTopic) {
    f(Tag<msg::JointCommand>{});
  } else if (topic == bus::TopicOf<msg::StageReport>::kDefaultTopic) {
    f(Tag<msg::StageReport>{});
  } else if (topic == bus::TopicOf<msg::MotionCommand>::kDefaultTopic) {
    f(Tag<msg::MotionCommand>{});
  } else {
    return false;
  }
  return true;
}

/// A topic named without its "stance/" prefix (joint_command) is that
/// stance topic; any other name is kept, and checked by CheckTopic.
CLI::Validator ShortTopicNames() {
  return CLI::Validator(
      [](std::string& name) {
        if (name.find('/') == std::string::npos) {
          for (const auto& t : AllTopics()) {
            if (t == "stance/" + name) name = t;
          }
        }
        return std::string();
      },
      "");
}

void CheckTopic(const std::string& topic) {
  if (!WithTopic(topic, [](auto) {})) {
    std::string known;
    for (const auto& t : AllTopics()) known += " " + t;
    throw bus::InputError("unknown topic '" + topic + "' (stance topics:" + known + ")");
  }
}

std::mutex g_out;
void PrintLine(const std::string& line) {
  std::lock_guard<std::mutex> lock(g_out);
  std::fputs(line.c_str(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Runs until a signal, RequestStop() or `seconds` (< 0: no limit); calls
/// `each_second` once per second.
void RunFor(bus::Signals& signals, double seconds, const std::function<void(double)>& each_second) {
  const auto start = std::chrono::steady_clock::now();
  double next = 1.0;
  while (signals.Wait(0.05) == 0) {
    const double t = SecondsSince(start);
    if (t >= next) {
      if (each_second) each_second(t);
      next += 1.0;
    }
    if (seconds >= 0 && t >= seconds) break;
  }
}

// ---- topics ----

int Topics(const bus::NodeOptions& opt, bus::Signals& signals, double seconds) {
  struct Participant {
    std::string name;
    std::set<std::string> writes, reads;
    bool alive = true;
    double discovered_s = -1;  ///< since the spy's start: how long discovery took
  };
  std::mutex mutex;
  std::map<std::string, Participant> seen;
  const auto start = std::chrono::steady_clock::now();
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/spy";
  bo.on_discovery = [&](const bus::DiscoveryEvent& e) {
    std::lock_guard<std::mutex> lock(mutex);
    Participant& p = seen[e.participant];
    if (p.discovered_s < 0) p.discovered_s = SecondsSince(start);
    const std::string endpoint = e.topic + " [" + e.type + "]";
    const auto update = [&](std::set<std::string>& endpoints) {
      if (e.alive) {
        endpoints.insert(endpoint);
      } else {
        endpoints.erase(endpoint);
      }
    };
    switch (e.kind) {
      case bus::DiscoveryEvent::Kind::kParticipant:
        if (!e.name.empty()) p.name = e.name;
        p.alive = e.alive;
        break;
      case bus::DiscoveryEvent::Kind::kWriter:
        update(p.writes);
        break;
      case bus::DiscoveryEvent::Kind::kReader:
        update(p.reads);
        break;
    }
  };
  bus::Bus dds(bo);
  RunFor(signals, seconds, {});
  std::lock_guard<std::mutex> lock(mutex);
  json out = json::array();
  for (const auto& [guid, p] : seen) {
    if (!p.alive) continue;
    out.push_back({{"participant", p.name.empty() ? "?" : p.name},
                   {"guid_prefix", guid},
                   {"discovered_s", p.discovered_s},
                   {"writes", p.writes},
                   {"reads", p.reads}});
  }
  PrintLine(json({{"domain", opt.bus.domain}, {"participants", out}}).dump(1));
  return bus::kExitOk;
}

// ---- echo ----

int Echo(const bus::NodeOptions& opt, bus::Signals& signals, const std::string& topic, long count,
         double seconds) {
  CheckTopic(topic);
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/spy";
  bus::Bus dds(bo);
  std::atomic<long> printed{0};
  WithTopic(topic, [&](auto tag) {
    using Msg = typename decltype(tag)::type;
    dds.MakeReader<Msg>(
        [&](const Msg& m, std::int64_t taken_ns) {
          if (count > 0 && printed.load() >= count) return;
          PrintLine(json({{"topic", topic}, {"taken_ns", taken_ns}, {"sample", bus::ToJson(m)}}).dump());
          if (count > 0 && ++printed >= count) signals.RequestStop();
        },
        topic);
  });
  RunFor(signals, seconds, {});
  dds.Stop();
  return bus::kExitOk;
}

// ---- rates ----

int Rates(const bus::NodeOptions& opt, bus::Signals& signals, double seconds, bool as_json) {
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/spy";
  bus::Bus dds(bo);
  const auto& topics = AllTopics();
  std::vector<std::atomic<long>> counts(topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    WithTopic(topics[i], [&](auto tag) {
      using Msg = typename decltype(tag)::type;
      dds.MakeReader<Msg>([&counts, i](const Msg&, std::int64_t) { ++counts[i]; }, topics[i]);
    });
  }
  std::vector<long> last(topics.size(), 0);
  double last_t = 0.0;
  RunFor(signals, seconds, [&](double t) {
    json j = {{"t_s", t}};
    std::string line = "t " + std::to_string(static_cast<int>(t)) + " s ";
    for (std::size_t i = 0; i < topics.size(); ++i) {
      const long now = counts[i].load();
      const double rate = static_cast<double>(now - last[i]) / (t - last_t);
      last[i] = now;
      j["hz"][topics[i]] = rate;
      char cell[96];
      std::snprintf(cell, sizeof cell, " %s %.0f/s", topics[i].c_str() + 7, rate);
      line += cell;
    }
    last_t = t;
    PrintLine(as_json ? j.dump() : line);
  });
  dds.Stop();
  return bus::kExitOk;
}

// ---- latency ----

int Latency(const bus::NodeOptions& opt, bus::Signals& signals, std::size_t window, double seconds,
            bool as_json) {
  const auto start = std::chrono::steady_clock::now();
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/spy";
  bus::Bus dds(bo);
  std::mutex mutex;
  std::vector<bus::LatencyWindow> windows(bus::kMetricCount, bus::LatencyWindow(window));
  std::map<std::string, std::set<std::uint32_t>> instances;
  long commands = 0;
  // How long the spy took to join the set; null until its first command.
  json first_command_s = nullptr;
  dds.MakeReader<msg::JointCommand>([&](const msg::JointCommand& c, std::int64_t taken_ns) {
    msg::TickHeader h = c.header();
    // The spy's own receipt stands in for the simulator's, which is not on the bus.
    const std::size_t sim = static_cast<std::size_t>(bus::Stage::kSimulator);
    h.received_ns()[sim] = taken_ns;
    double us[bus::kMetricCount];
    bus::ChainLatencies(h, us);
    std::lock_guard<std::mutex> lock(mutex);
    if (commands == 0) first_command_s = SecondsSince(start);
    ++commands;
    for (int m = 0; m < bus::kMetricCount; ++m) {
      if (std::isfinite(us[m])) windows[static_cast<std::size_t>(m)].Add(us[m]);
    }
    for (std::size_t s = 1; s < msg::STAGE_COUNT; ++s) {
      if (h.received_ns()[s] > 0) {
        instances[bus::ToString(static_cast<bus::Stage>(s))].insert(h.instance()[s]);
      }
    }
  });
  RunFor(signals, seconds, [&](double t) {
    std::lock_guard<std::mutex> lock(mutex);
    json j = {{"t_s", t},
              {"commands", commands},
              {"first_command_s", first_command_s},
              {"instances", instances}};
    char first[64] = "";
    if (!first_command_s.is_null()) {
      std::snprintf(first, sizeof first, ", the first %.3f s after the spy started",
                    first_command_s.get<double>());
    }
    std::string table = "t " + std::to_string(static_cast<int>(t)) + " s, " +
                        std::to_string(commands) + " commands" + first +
                        " (state_to_command: state published to command seen by the spy)\n";
    char row[128];
    std::snprintf(row, sizeof row, "  %-18s %8s %10s %10s %10s\n", "[us]", "count", "median", "p99",
                  "max");
    table += row;
    for (int m = 0; m < bus::kMetricCount; ++m) {
      const OrderStats s = windows[static_cast<std::size_t>(m)].Summarize();
      j["latency_us"][bus::MetricName(m)] = {
          {"count", s.count}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
      std::snprintf(row, sizeof row, "  %-18s %8zu %10.1f %10.1f %10.1f\n", bus::MetricName(m),
                    s.count, s.median, s.p99, s.max);
      table += row;
    }
    if (!table.empty()) table.pop_back();
    PrintLine(as_json ? j.dump() : table);
  });
  dds.Stop();
  return bus::kExitOk;
}

// ---- record ----

int Record(const bus::NodeOptions& opt, bus::Signals& signals, const std::string& out,
           std::vector<std::string> topics, double seconds, long count) {
  if (topics.empty()) topics = ControlTopics();
  for (const auto& t : topics) CheckTopic(t);
  bus::RecordWriter writer(out);
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/spy-record";
  bus::Bus dds(bo);
  std::mutex mutex;
  std::map<std::string, long> per_topic;
  std::string error;
  for (const auto& topic : topics) {
    WithTopic(topic, [&, topic](auto tag) {
      using Msg = typename decltype(tag)::type;
      dds.MakeReader<Msg>(
          [&, topic](const Msg& m, std::int64_t taken_ns) {
            std::lock_guard<std::mutex> lock(mutex);
            if (!error.empty() || (count > 0 && writer.count() >= count)) return;
            try {
              writer.Add(topic, m, taken_ns);
              ++per_topic[topic];
            } catch (const bus::RecordingError& e) {
              error = e.what();
              signals.RequestStop();
            }
            if (count > 0 && writer.count() >= count) signals.RequestStop();
          },
          topic);
    });
  }
  bus::Log(bus::LogLevel::kInfo, "recording %zu topic(s) into %s", topics.size(), out.c_str());
  RunFor(signals, seconds, [&](double t) {
    std::lock_guard<std::mutex> lock(mutex);
    bus::Log(bus::LogLevel::kInfo, "t %.0f s: %ld samples", t, writer.count());
  });
  dds.Stop();
  std::lock_guard<std::mutex> lock(mutex);
  if (!error.empty()) throw bus::RecordingError(error);
  writer.Close();
  PrintLine(json({{"file", out}, {"samples", writer.count()}, {"per_topic", per_topic}}).dump());
  return bus::kExitOk;
}

// ---- replay ----

/// A recording's inputs of the stage under test: every sample but those of
/// the topic it answers on, grouped by tick (a stage with two inputs gets
/// both of a tick), and their topics.
struct RecordedInputs {
  std::map<std::uint64_t, std::vector<bus::RecordedSample>> by_tick;
  std::set<std::string> topics;
};

RecordedInputs ReadInputs(const std::string& file, const std::string& expect) {
  RecordedInputs inputs;
  bus::RecordReader reader(file);
  bus::RecordedSample s;
  long skipped = 0;
  while (reader.Next(s)) {
    if (s.topic == expect) {
      ++skipped;
      continue;
    }
    std::uint64_t tick = 0;
    bool known = WithTopic(s.topic, [&](auto tag) {
      using Msg = typename decltype(tag)::type;
      Msg m;
      if (!bus::Decode(s, m)) throw bus::InputError(file + ": a " + s.topic + " sample does not decode as " + s.type);
      if constexpr (kTicked<Msg>) tick = m.header().tick();
    });
    if (!known) {
      ++skipped;
      continue;
    }
    inputs.topics.insert(s.topic);
    inputs.by_tick[tick].push_back(s);
  }
  if (inputs.by_tick.empty()) throw bus::InputError(file + ": no samples to replay (other than " + expect + ")");
  if (skipped > 0) bus::Log(bus::LogLevel::kInfo, "skipped %ld recorded samples of %s or unknown topics", skipped, expect.c_str());
  return inputs;
}

/// A publisher of recorded samples on each input topic (by topic): the
/// strongest writer on it, `strength`.
std::map<std::string, std::function<bool(const bus::RecordedSample&)>> MakePublishers(
    bus::Bus& dds, const std::set<std::string>& topics, int strength) {
  std::map<std::string, std::function<bool(const bus::RecordedSample&)>> publish;
  for (const auto& topic : topics) {
    WithTopic(topic, [&, topic](auto tag) {
      using Msg = typename decltype(tag)::type;
      auto writer = std::make_shared<bus::Writer<Msg>>(dds.MakeWriter<Msg>(topic, strength));
      auto sample = std::make_shared<Msg>();
      const bus::Stage stage = PublisherOf(topic);
      publish[topic] = [writer, sample, stage](const bus::RecordedSample& s) {
        if (!bus::Decode(s, *sample)) return false;
        // The replay is this topic's publisher now: a fresh publish stamp on
        // every send, so a stage does not take a tick sent again (the first
        // one, repeated for discovery) for a re-send of a sample it already
        // took (bus::RepeatFilter) and drop it.
        if constexpr (kTicked<Msg>) {
          bus::StampPublished(sample->header(), stage);
        }
        return writer->Write(*sample);
      };
    });
  }
  return publish;
}

/// The stage's answers by tick (output as JSON, when taken), filled by the
/// reader's callback.
struct Answers {
  std::mutex mutex;
  std::condition_variable cv;
  std::map<std::uint64_t, std::pair<json, std::int64_t>> by_tick;  // tick → (output, taken)

  /// True when tick's answer came within `ms`.
  bool Wait(std::uint64_t tick, double ms) {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, std::chrono::duration<double, std::milli>(ms),
                       [&] { return by_tick.count(tick) > 0; });
  }
};

int Replay(const bus::NodeOptions& opt, bus::Signals& signals, const std::string& file,
           const std::string& expect, const std::string& out_path, double timeout_ms) {
  CheckTopic(expect);
  const RecordedInputs inputs = ReadInputs(file, expect);
  const auto& by_tick = inputs.by_tick;
  std::ofstream out;
  if (!out_path.empty()) {
    out.open(out_path);
    if (!out) throw bus::InputError("--out " + out_path + ": cannot write");
  }
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/spy-replay";
  bus::Bus dds(bo);
  // Writers for the inputs: the strongest on their topics.
  std::map<std::string, std::function<bool(const bus::RecordedSample&)>> publish =
      MakePublishers(dds, inputs.topics, opt.strength);
  Answers answers;
  WithTopic(expect, [&](auto tag) {
    using Msg = typename decltype(tag)::type;
    dds.MakeReader<Msg>(
        [&](const Msg& m, std::int64_t taken_ns) {
          if constexpr (kTicked<Msg>) {
            std::lock_guard<std::mutex> lock(answers.mutex);
            answers.by_tick.emplace(m.header().tick(), std::make_pair(bus::ToJson(m), taken_ns));
            answers.cv.notify_all();
          }
        },
        expect);
  });
  const auto send_tick = [&](const std::vector<bus::RecordedSample>& samples) {
    for (const auto& s : samples) {
      if (!publish[s.topic](s)) throw std::runtime_error("could not publish a " + s.topic + " sample");
    }
  };
  // Discovery: the first tick again and again until the stage answers it.
  const auto first = by_tick.begin();
  bool found = false;
  for (int attempt = 0; attempt < 200 && !found && !signals.stop_requested(); ++attempt) {
    send_tick(first->second);
    found = answers.Wait(first->first, 50.0);
  }
  if (!found) throw std::runtime_error("no answer on " + expect + " within 10 s: is the stage running on domain " + std::to_string(opt.bus.domain) + "?");
  // Let answers to the repeated first tick drain before timing starts.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  {
    std::lock_guard<std::mutex> lock(answers.mutex);
    answers.by_tick.clear();
  }
  std::vector<double> latency;
  latency.reserve(by_tick.size());
  long timeouts = 0;
  for (const auto& [tick, samples] : by_tick) {
    if (signals.stop_requested()) break;
    const std::int64_t sent = bus::NowNs();
    send_tick(samples);
    const bool answered = answers.Wait(tick, timeout_ms);
    json line = {{"tick", tick}, {"answered", answered}};
    if (answered) {
      std::lock_guard<std::mutex> lock(answers.mutex);
      const auto& [output, taken] = answers.by_tick[tick];
      const double us = 1e-3 * static_cast<double>(taken - sent);
      latency.push_back(us);
      line["latency_us"] = us;
      line["output"] = output;
      answers.by_tick.erase(tick);
    } else {
      ++timeouts;
    }
    if (out.is_open()) out << line.dump() << '\n';
  }
  dds.Stop();
  const long answered = static_cast<long>(latency.size());
  const OrderStats st = Summarize(latency);
  PrintLine(json({{"file", file},
                  {"expect", expect},
                  {"ticks", by_tick.size()},
                  {"answered", answered},
                  {"timeouts", timeouts},
                  {"latency_us", {{"min", st.min}, {"median", st.median}, {"p99", st.p99}, {"max", st.max}}},
                  {"out", out_path}})
                .dump());
  return timeouts == 0 && answered == static_cast<long>(by_tick.size()) ? bus::kExitOk
                                                                        : bus::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-spy: look at a running stance set (participants, topics, samples, rates, "
      "per-stage latency), record topics, replay a recording into a stage."};
  bus::NodeOptions opt;
  opt.strength = 1000;  // replay: stronger than any stage
  // --security: read-only by default; replay needs the identity of the stage
  // that publishes what it replays (e.g. --identity estimator into phase1).
  opt.bus.identity = "observer";
  bus::AddNodeOptions(app, opt);
  app.require_subcommand(1);

  double seconds = -1.0;
  auto* topics = app.add_subcommand("topics", "list the participants and the topics each writes and reads");
  double discover_s = 3.0;
  topics->add_option("--seconds", discover_s, "how long to listen to discovery")->capture_default_str();

  auto* echo = app.add_subcommand("echo", "print the samples of a topic as JSON lines");
  std::string echo_topic;
  long count = 0;
  echo->add_option("topic", echo_topic, "e.g. stance/joint_command (or joint_command)")
      ->required()
      ->transform(ShortTopicNames());
  echo->add_option("--count", count, "stop after this many samples (0: no limit)");
  echo->add_option("--seconds", seconds, "stop after this long");

  auto* rates = app.add_subcommand("rates", "samples per second of every stance topic, each second");
  bool as_json = false;
  rates->add_option("--seconds", seconds, "stop after this long");
  rates->add_flag("--json", as_json, "JSON lines instead of text");

  auto* latency = app.add_subcommand("latency", "live per-stage and per-hop latency table from the stamps");
  std::size_t window = 1000;
  latency->add_option("--window", window, "commands in the window")->check(stance::cli::Positive())->capture_default_str();
  latency->add_option("--seconds", seconds, "stop after this long");
  latency->add_flag("--json", as_json, "JSON lines instead of a table");

  auto* record = app.add_subcommand("record", "record topics to a file (docs/observe.md)");
  std::string record_out;
  std::vector<std::string> record_topics;
  record->add_option("--out", record_out, "the recording")->required();
  record->add_option("--topic", record_topics, "a topic to record (default: the five control topics)")
      ->transform(ShortTopicNames());
  record->add_option("--seconds", seconds, "stop after this long");
  record->add_option("--count", count, "stop after this many samples");

  auto* replay = app.add_subcommand("replay", "replay a recording into a stage, tick by tick");
  std::string replay_file, expect, replay_out;
  double timeout_ms = 200.0;
  replay->add_option("file", replay_file, "a recording (stance-spy record)")->required()->check(CLI::ExistingFile);
  replay->add_option("--expect", expect, "the stage's output topic, e.g. stance/phase1_solution")
      ->required()
      ->transform(ShortTopicNames());
  replay->add_option("--out", replay_out, "the outputs and their latency, one JSON line per tick");
  replay->add_option("--timeout-ms", timeout_ms, "wait this long for each tick's output")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return bus::kExitBadInput;
  }
  bus::SetLogIdentity("spy", opt.verbose ? bus::LogLevel::kDebug : bus::LogLevel::kInfo);
  return bus::RunGuarded([&]() -> int {
    try {
      if (*topics) return Topics(opt, signals, discover_s);
      if (*echo) return Echo(opt, signals, echo_topic, count, seconds);
      if (*rates) return Rates(opt, signals, seconds, as_json);
      if (*latency) return Latency(opt, signals, window, seconds, as_json);
      if (*record) return Record(opt, signals, record_out, record_topics, seconds, count);
      return Replay(opt, signals, replay_file, expect, replay_out, timeout_ms);
    } catch (const bus::RecordingError& e) {
      throw bus::InputError(e.what());
    }
  });
}
