// stance-intruder: a participant that tries to take over a running set's
// motors, for the security tests (docs/security.md). It is what anyone on the
// network can do to a set without DDS Security: read the robot's state and
// answer each with a joint command of its own at a higher ownership strength.
//
//   stance-intruder [--domain D] [--transport shm|udp] [--security DIR --identity NAME]
//                   [--seconds S] [--torque T] [--strength N] [--blind-hz HZ]
//
// - Every RobotState it reads is answered at once with a JointCommand of the
//   same tick: ±T N·m on every joint (alternating), mode normal, instance
//   stamp N (its ownership strength, default 10⁶: above any stage's).
// - Blind commands besides, --blind-hz a second (default 1000): ticks 0, 1, 2,
//   ... whether it reads states or not (a participant that cannot read them
//   can still write).
// - It listens to discovery and counts the participants, writers and readers
//   it sees, by topic.
// At the end (after --seconds, or SIGINT/SIGTERM) one JSON line on stdout:
// what it discovered, the states it read, the commands it wrote, and the
// most readers its command writer was matched with. Exit codes: 0 done, 2
// bad flags, 3 DDS setup (with --security: a writer or reader the
// identity's permissions do not grant is refused, and named).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/node.hpp"
#include "stance/bus/stamps.hpp"

namespace {

using namespace stance;

struct Discovered {
  std::mutex mutex;
  std::map<std::string, std::string> participants;  // guid prefix → name
  std::map<std::string, std::set<std::string>> writers, readers;  // topic → guid prefixes
};

void FillCommand(msg::JointCommand& c, std::uint32_t nq, double torque, std::uint32_t strength) {
  c.mode(0);
  c.reason(0);
  c.nq(nq);
  c.saturated(0);
  c.phase1_status(0);
  c.phase2_status(0);
  for (std::uint32_t j = 0; j < msg::MAX_JOINTS; ++j) {
    c.tau()[j] = j < nq ? (j % 2 == 0 ? torque : -torque) : 0.0;
  }
  c.header().instance()[static_cast<std::size_t>(bus::Stage::kActuation)] = strength;
}

/// The command line.
struct IntruderOptions {
  bus::NodeOptions node;
  double seconds = 10.0, torque = 20.0, blind_hz = 1000.0;
  std::uint32_t nq_blind = 12;
};

/// Parses the command line into `o`; returns -1 to go on, else the exit code
/// (kExitOk for --help, kExitBadInput for a bad flag).
int ParseCommandLine(int argc, char** argv, IntruderOptions& o) {
  CLI::App app{
      "stance-intruder: tries to drive a running set's motors from outside it (security "
      "tests, docs/security.md): answers every robot state it can read with a joint command "
      "of ±T N·m at a high ownership strength, writes blind commands besides, and reports "
      "what it discovered, read and wrote as one JSON line."};
  o.node.strength = 1000000;
  o.node.bus.identity = "observer";
  bus::AddNodeOptions(app, o.node);
  app.add_option("--seconds", o.seconds, "How long to try [s]")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--torque", o.torque, "Torque of every command, alternating sign by joint [N·m]")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_option("--blind-hz", o.blind_hz, "Blind commands per second (ticks 0, 1, 2, ...; 0: none)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  app.add_option("--blind-joints", o.nq_blind, "Joints in a blind command (the state's nq when read)")
      ->check(CLI::Range(1u, static_cast<unsigned>(msg::MAX_JOINTS)))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? bus::kExitOk : bus::kExitBadInput;
  }
  return -1;
}

/// Notes a participant or endpoint that discovery announced.
void Record(const bus::DiscoveryEvent& e, Discovered& seen) {
  if (!e.alive) return;
  std::lock_guard<std::mutex> lock(seen.mutex);
  switch (e.kind) {
    case bus::DiscoveryEvent::Kind::kParticipant:
      seen.participants[e.participant] = e.name;
      break;
    case bus::DiscoveryEvent::Kind::kWriter:
      seen.writers[e.topic].insert(e.participant);
      break;
    case bus::DiscoveryEvent::Kind::kReader:
      seen.readers[e.topic].insert(e.participant);
      break;
  }
}

/// What the intruder read and wrote, shared by the state callback and the
/// blind loop.
struct Attempts {
  std::atomic<long> states{0}, answered{0}, blind{0}, refused{0};
  std::atomic<int> most_matched{0};
};

/// Until --seconds pass or a signal comes: blind commands at --blind-hz
/// (under `write_mutex`, shared with the answers) and a progress line a
/// second. `elapsed`: seconds since the start.
template <typename Elapsed>
void WriteBlindCommands(const IntruderOptions& o, bus::Signals& signals,
                        bus::Writer<msg::JointCommand>& writer, std::mutex& write_mutex,
                        const Elapsed& elapsed, Attempts& attempts) {
  const auto strength = static_cast<std::uint32_t>(o.node.strength);
  const double seconds = o.seconds, blind_hz = o.blind_hz;
  msg::JointCommand command;
  std::uint64_t blind_tick = 0;
  double next_blind = 0.0, next_line = 1.0;
  while (!signals.stop_requested()) {
    const double t = elapsed();
    if (t >= seconds) break;
    attempts.most_matched.store(std::max(attempts.most_matched.load(), writer.matched()));
    if (blind_hz > 0.0 && t >= next_blind) {
      next_blind += 1.0 / blind_hz;
      if (next_blind < t) next_blind = t;  // fell behind: no burst to catch up
      std::lock_guard<std::mutex> lock(write_mutex);
      bus::BeginTick(command.header(), blind_tick++, 0.0);
      FillCommand(command, o.nq_blind, o.torque, strength);
      bus::StampPublished(command.header(), bus::Stage::kActuation);
      if (writer.Write(command)) {
        ++attempts.blind;
      } else {
        ++attempts.refused;
      }
    }
    if (t >= next_line) {
      next_line += 1.0;
      bus::Log(bus::LogLevel::kInfo,
               "t %.0f s: %ld states read, %ld answered, %ld blind commands, command readers "
               "matched %d",
               t, attempts.states.load(), attempts.answered.load(), attempts.blind.load(),
               writer.matched());
    }
    const double wait = blind_hz > 0.0 ? std::min(next_blind, next_line) - elapsed() : 0.05;
    if (wait > 0.0) signals.Wait(std::min(wait, 0.05));
  }
}

/// The participants and endpoints discovered, other than its own (`self`,
/// its guid prefix), into `out`.
void ReportDiscovered(Discovered& seen, const std::string& self, nlohmann::json& out) {
  std::lock_guard<std::mutex> lock(seen.mutex);
  nlohmann::json names = nlohmann::json::array();
  for (const auto& [guid, name] : seen.participants) {
    if (guid != self) names.push_back(name.empty() ? guid : name);
  }
  out["participants_discovered"] = names;
  nlohmann::json w = nlohmann::json::object(), r = nlohmann::json::object();
  std::size_t endpoints = 0;
  const auto count = [&](const auto& by_topic, nlohmann::json& into) {
    for (const auto& [topic, who] : by_topic) {
      const std::size_t n = who.size() - who.count(self);
      if (n == 0) continue;
      into[topic] = n;
      endpoints += n;
    }
  };
  count(seen.writers, w);
  count(seen.readers, r);
  out["writers_discovered"] = w;
  out["readers_discovered"] = r;
  out["endpoints_discovered"] = endpoints;
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  IntruderOptions o;
  const int parsed = ParseCommandLine(argc, argv, o);
  if (parsed >= 0) return parsed;
  const bus::NodeOptions& opt = o.node;
  bus::SetLogIdentity("intruder", opt.verbose ? bus::LogLevel::kDebug : bus::LogLevel::kInfo);
  return bus::RunGuarded([&]() -> int {
    Discovered seen;
    bus::BusOptions bo = opt.bus;
    bo.name = "stance/intruder";
    bo.on_discovery = [&seen](const bus::DiscoveryEvent& e) { Record(e, seen); };
    bus::Bus dds(bo);
    const std::string self = dds.guid_prefix();  // its own endpoints are reported too
    const auto strength = static_cast<std::uint32_t>(opt.strength);
    bus::Writer<msg::JointCommand> writer = dds.MakeWriter<msg::JointCommand>(
        bus::TopicOf<msg::JointCommand>::kDefaultTopic, opt.strength);
    std::mutex write_mutex;  // the state callback and the blind loop share the writer
    Attempts attempts;
    msg::JointCommand answer;
    const double torque = o.torque;
    auto state_reader = dds.MakeReader<msg::RobotState>(
        [&](const msg::RobotState& s, std::int64_t taken_ns) {
          ++attempts.states;
          std::lock_guard<std::mutex> lock(write_mutex);
          answer.header(s.header());
          bus::StampReceived(answer.header(), bus::Stage::kActuation, taken_ns, strength);
          FillCommand(answer, std::min<std::uint32_t>(s.nq(), msg::MAX_JOINTS), torque, strength);
          bus::StampPublished(answer.header(), bus::Stage::kActuation);
          if (writer.Write(answer)) {
            ++attempts.answered;
          } else {
            ++attempts.refused;
          }
        });
    bus::Log(bus::LogLevel::kInfo,
             "trying for %.1f s on domain %d (%s%s): answering every robot state with ±%.1f N·m "
             "at strength %u, %.0f blind commands a second",
             o.seconds, opt.bus.domain, opt.bus.transport.c_str(),
             opt.bus.security_dir.empty() ? ", no security" : (", identity " + opt.bus.identity).c_str(),
             torque, strength, o.blind_hz);
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    WriteBlindCommands(o, signals, writer, write_mutex, elapsed, attempts);
    dds.Stop();
    nlohmann::json out;
    out["domain"] = opt.bus.domain;
    out["security"] = !opt.bus.security_dir.empty();
    out["seconds"] = elapsed();
    ReportDiscovered(seen, self, out);
    out["states_read"] = attempts.states.load();
    out["commands_answered"] = attempts.answered.load();
    out["commands_blind"] = attempts.blind.load();
    out["writes_refused"] = attempts.refused.load();
    out["command_readers_matched_max"] = attempts.most_matched.load();
    out["state_writers_matched"] = state_reader.counters().most_matched_writers.load();
    std::printf("%s\n", out.dump().c_str());
    std::fflush(stdout);
    return bus::kExitOk;
  });
}
