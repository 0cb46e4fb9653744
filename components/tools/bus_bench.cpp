// stance-bus-bench: the cost of one DDS hop with stance's own topics, types
// and QoS profiles, measured as a ping-pong. The pinger writes RobotState k
// (the largest control message after ContactProblem), the echo answers with
// JointCommand k from inside its reader callback, exactly as a stage does;
// the pinger waits for the answer, then sleeps until the next period.
//
//   --mode process   the echo runs in a child process (forked before any DDS
//                    entity exists): the hop of the distributed set
//   --mode inproc    the echo is a second participant in this process
//
// One-way hop times come from the CLOCK_MONOTONIC stamps in the messages
// (the same clock in every process of a host). Prints one JSON object:
// round trip, both hops and the pinger's Write() call, each {count,min_us,median_us,p99_us,max_us}.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/latency_window.hpp"
#include "stance/bus/node.hpp"
#include "stance/bus/stamps.hpp"

namespace {

using stance::bus::Bus;
using stance::bus::BusOptions;
using stance::bus::NowNs;
namespace msg = stance::msg;

constexpr std::size_t kPing = static_cast<std::size_t>(stance::bus::Stage::kSimulator);
constexpr std::size_t kEcho = static_cast<std::size_t>(stance::bus::Stage::kEstimator);

/// Answers every RobotState with a JointCommand of the same tick, stamped.
struct Echo {
  explicit Echo(const BusOptions& options) : bus(options) {
    writer = bus.MakeWriter<msg::JointCommand>();
    reader = bus.MakeReader<msg::RobotState>([this](const msg::RobotState& s, std::int64_t taken) {
      command.header() = s.header();
      command.header().received_ns()[kEcho] = taken;
      command.header().published_ns()[kEcho] = NowNs();
      writer.Write(command);
    });
  }
  Bus bus;
  msg::JointCommand command;
  stance::bus::Writer<msg::JointCommand> writer;
  stance::bus::Reader<msg::RobotState> reader;
};

struct Result {
  std::vector<double> round_trip, hop_out, hop_back, write;
  long lost = 0;
};

nlohmann::json Stat(std::vector<double>& v) {
  const stance::bus::LatencySummary s = stance::bus::Summarize(v);
  return {{"count", s.count},   {"min_us", s.min}, {"median_us", s.median},
          {"p99_us", s.p99},    {"max_us", s.max}};
}

Result Ping(const BusOptions& options, long count, double period_ms, double timeout_s) {
  Bus bus(options);
  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t answered = ~0ull;
  msg::TickHeader answer;
  auto writer = bus.MakeWriter<msg::RobotState>();
  auto reader = bus.MakeReader<msg::JointCommand>(
      [&](const msg::JointCommand& c, std::int64_t taken) {
        std::lock_guard<std::mutex> lock(mutex);
        answer = c.header();
        answer.received_ns()[kPing] = taken;
        answered = c.header().tick();
        cv.notify_one();
      });
  // Discovery: until the echo matches us both ways (it answers tick 0).
  msg::RobotState state;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    stance::bus::BeginTick(state.header(), 0, 0.0);
    writer.Write(state);
    std::unique_lock<std::mutex> lock(mutex);
    if (cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return answered == 0; })) break;
    if (std::chrono::steady_clock::now() > give_up) {
      throw std::runtime_error("no echo within the timeout: discovery failed");
    }
  }
  Result r;
  r.round_trip.reserve(count);
  r.hop_out.reserve(count);
  r.hop_back.reserve(count);
  r.write.reserve(count);
  const auto period = std::chrono::duration<double, std::milli>(period_ms);
  auto next = std::chrono::steady_clock::now();
  for (long k = 1; k <= count; ++k) {
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
    stance::bus::BeginTick(state.header(), static_cast<std::uint64_t>(k), 0.0);
    const std::int64_t t0 = stance::bus::StampPublished(state.header(), stance::bus::Stage::kSimulator);
    writer.Write(state);
    r.write.push_back(1e-3 * static_cast<double>(NowNs() - t0));
    std::unique_lock<std::mutex> lock(mutex);
    if (!cv.wait_for(lock, std::chrono::milliseconds(100),
                     [&] { return answered == static_cast<std::uint64_t>(k); })) {
      ++r.lost;
      continue;
    }
    const auto& p = answer.published_ns();
    const auto& q = answer.received_ns();
    r.round_trip.push_back(1e-3 * static_cast<double>(q[kPing] - p[kPing]));
    r.hop_out.push_back(1e-3 * static_cast<double>(q[kEcho] - p[kPing]));
    r.hop_back.push_back(1e-3 * static_cast<double>(q[kPing] - p[kEcho]));
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "stance-bus-bench: the cost of one DDS hop with stance's topics, types and QoS "
      "profiles (ping-pong RobotState -> JointCommand). Prints one JSON object."};
  BusOptions options;
  options.domain = 77;
  std::string mode = "process";
  long count = 5000;
  double period_ms = 1.0;
  app.add_option("--domain", options.domain, "DDS domain id")->capture_default_str();
  app.add_option("--qos", options.qos_file, "Fast DDS XML profiles file (default: stance's)");
  app.add_option("--transport", options.transport, "participant profile: shm or udp")
      ->capture_default_str();
  app.add_option("--mode", mode, "process: echo in a child process; inproc: in this process")
      ->check(CLI::IsMember({"process", "inproc"}))
      ->capture_default_str();
  app.add_option("--count", count, "round trips measured")->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--period-ms", period_ms, "time between pings (1 ms: a 1 kHz loop)")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  std::string security;
  app.add_option("--security", security,
                 "DDS Security with the files of deploy/stance-security init DIR: the ping joins "
                 "as identity sim, the echo as actuation (docs/security.md)");
  CLI11_PARSE(app, argc, argv);
  options.security_dir = security;

  pid_t child = -1;
  try {
    std::unique_ptr<Echo> echo;
    if (mode == "process") {
      child = fork();
      if (child < 0) throw std::runtime_error("fork failed");
      if (child == 0) {
        BusOptions o = options;
        o.name = "stance/bus-bench-echo";
        o.identity = "actuation";  // reads robot_state, writes joint_command
        Echo e(o);
        pause();  // until the parent's SIGTERM
        _exit(0);
      }
    } else {
      BusOptions o = options;
      o.name = "stance/bus-bench-echo";
      o.identity = "actuation";
      echo = std::make_unique<Echo>(o);
    }
    options.name = "stance/bus-bench-ping";
    options.identity = "sim";  // writes robot_state, reads joint_command
    Result r = Ping(options, count, period_ms, 30.0);
    if (child > 0) {
      kill(child, SIGTERM);
      waitpid(child, nullptr, 0);
      child = -1;
    }
    nlohmann::json j;
    j["mode"] = mode;
    j["transport"] = options.transport;
    j["qos"] = options.qos_file.empty() ? "default" : options.qos_file;
    j["period_ms"] = period_ms;
    j["security"] = !security.empty();
    j["lost"] = r.lost;
    j["round_trip"] = Stat(r.round_trip);
    j["hop_state"] = Stat(r.hop_out);
    j["hop_command"] = Stat(r.hop_back);
    j["write_call"] = Stat(r.write);
    std::printf("%s\n", j.dump().c_str());
    return r.lost == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    if (child > 0) {
      kill(child, SIGTERM);
      waitpid(child, nullptr, 0);
    }
    std::fprintf(stderr, "stance-bus-bench: %s\n", e.what());
    return 3;
  }
}
