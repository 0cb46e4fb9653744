// stance-drive: drive a running set from the command line. Publishes a
// velocity command (MotionCommand, the field's twist convention, heading
// frame) on stance/motion_command, which the estimator's walking motion
// follows (docs/launch.md, "Driving the robot").
//
//   writes  stance/motion_command  (MotionCommand, --rate Hz)
//
//   stance-drive [--domain N] [--qos FILE] [--transport shm|udp] [--gait stand|crawl|trot]
//                [--speed V] [--lateral V] [--yaw-rate W] [--height H] [--rate HZ]
//                [--duration S] [--once] [--no-stop-on-exit]
//
// One line a second on stdout: what it sends and how many readers matched.
// On exit (SIGINT/SIGTERM or --duration) it sends a stop (gait stand, zero
// speeds) unless --no-stop-on-exit; the estimator also stops by itself when
// the commands stop coming (its --command-timeout). Exit codes: 0 clean,
// 1 --once found no reader, 2 bad flags, 3 DDS setup.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/convert.hpp"
#include "stance/bus/node.hpp"
#include "stance/bus/stamps.hpp"
#include "stance/core/motion_command.hpp"

namespace {

using namespace stance;

struct DriveOptions {
  std::string gait = "trot";
  MotionCommand command;
  double rate = 20.0;       ///< [Hz]
  double duration = -1.0;   ///< [s]; < 0: until a signal
  bool once = false;
  bool stop_on_exit = true;
  double match_timeout = 5.0;  ///< --once: wait this long for a reader [s]
};

/// Every number finite; speeds only with a gait that moves. Throws bus::InputError.
void Check(const DriveOptions& d) {
  const MotionCommand& c = d.command;
  const std::pair<const char*, double> numbers[] = {{"--speed", c.forward_speed},
                                                    {"--lateral", c.lateral_speed},
                                                    {"--yaw-rate", c.yaw_rate},
                                                    {"--height", c.base_height},
                                                    {"--rate", d.rate}};
  for (const auto& [flag, value] : numbers) {
    if (!std::isfinite(value)) throw bus::InputError(std::string(flag) + ": not a finite number");
  }
  if (c.gait == Gait::kStand &&
      (c.forward_speed != 0.0 || c.lateral_speed != 0.0 || c.yaw_rate != 0.0)) {
    throw bus::InputError(
        "--speed/--lateral/--yaw-rate: gait stand does not move; use --gait crawl or trot");
  }
}

std::string Describe(const MotionCommand& c) {
  char text[200];
  char height[32] = "nominal";
  if (c.base_height > 0.0) std::snprintf(height, sizeof height, "%.3f m", c.base_height);
  std::snprintf(text, sizeof text,
                "%s, forward %.3f m/s, lateral %.3f m/s, yaw rate %.3f rad/s, height %s",
                ToString(c.gait), c.forward_speed, c.lateral_speed, c.yaw_rate, height);
  return text;
}

class Driver {
 public:
  explicit Driver(bus::Bus& dds) : writer_(dds.MakeWriter<msg::MotionCommand>()) {}
  bool Send(const MotionCommand& c) {
    bus::ToMessage(c, message_);
    message_.sequence_number(sequence_);
    message_.source_ns(bus::NowNs());
    if (!writer_.Write(message_)) return false;
    ++sequence_;
    return true;
  }
  int matched() const { return writer_.matched(); }
  std::uint64_t sent() const { return sequence_; }
  bool Flush(double seconds) { return writer_.WaitForAcknowledgments(seconds); }

 private:
  bus::Writer<msg::MotionCommand> writer_;
  msg::MotionCommand message_;
  std::uint64_t sequence_ = 0;
};

void Print(const char* line) {
  std::fputs(line, stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

/// --once: one command, after the first reader matched; the writer waits for
/// its acknowledgment before the process ends.
int SendOnce(bus::Signals& signals, Driver& driver, const DriveOptions& d) {
  const auto start = std::chrono::steady_clock::now();
  const double wait_s = d.duration >= 0.0 ? d.duration : d.match_timeout;
  while (driver.matched() == 0) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (t >= wait_s || signals.Wait(0.02) != 0) {
      bus::Log(bus::LogLevel::kError, "no reader of %s matched within %.1f s: nothing sent",
               bus::TopicOf<msg::MotionCommand>::kDefaultTopic, t);
      return bus::kExitFailure;
    }
  }
  if (!driver.Send(d.command)) throw std::runtime_error("DDS refused the command");
  driver.Flush(1.0);
  char line[320];
  std::snprintf(line, sizeof line, "sent once: %s; %d reader(s) matched",
                Describe(d.command).c_str(), driver.matched());
  Print(line);
  return bus::kExitOk;
}

/// Sends at the rate until a signal or the duration, a line a second, then the stop.
int SendAtRate(bus::Signals& signals, Driver& driver, const DriveOptions& d) {
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(1e9 / d.rate));
  const std::int64_t start = bus::NowNs();
  const std::int64_t end = d.duration >= 0.0
                               ? start + static_cast<std::int64_t>(std::llround(d.duration * 1e9))
                               : std::numeric_limits<std::int64_t>::max();
  std::int64_t next_send = start, next_line = start + 1'000'000'000;
  std::uint64_t failures = 0;
  for (;;) {
    std::int64_t now = bus::NowNs();
    if (now >= end) break;
    if (now >= next_send) {
      if (!driver.Send(d.command)) ++failures;
      next_send += period_ns;
      if (next_send < now) next_send = now + period_ns;  // late: no burst to catch up
    }
    if (now >= next_line) {
      char line[320];
      std::snprintf(line, sizeof line, "t %.0f s: sent %llu (%s); %d reader(s) matched%s",
                    1e-9 * static_cast<double>(now - start),
                    static_cast<unsigned long long>(driver.sent()), Describe(d.command).c_str(),
                    driver.matched(), failures > 0 ? "; some writes refused" : "");
      Print(line);
      next_line += 1'000'000'000;
    }
    const std::int64_t wake = std::min({next_send, next_line, end});
    if (signals.Wait(1e-9 * static_cast<double>(std::max<std::int64_t>(wake - bus::NowNs(), 0))) !=
        0) {
      break;
    }
  }
  char line[320];
  if (d.stop_on_exit) {
    MotionCommand stop = d.command;
    stop.gait = Gait::kStand;
    stop.forward_speed = stop.lateral_speed = stop.yaw_rate = 0.0;
    const bool sent = driver.Send(stop);
    const bool acked = sent && driver.Flush(0.5);
    std::snprintf(line, sizeof line, "stop sent (%s)%s; %llu commands in all", Describe(stop).c_str(),
                  !sent ? ": DDS refused it" : acked ? ", acknowledged" : ", not acknowledged in 0.5 s",
                  static_cast<unsigned long long>(driver.sent()));
  } else {
    driver.Flush(0.2);
    std::snprintf(line, sizeof line, "no stop sent (--no-stop-on-exit); %llu commands in all",
                  static_cast<unsigned long long>(driver.sent()));
  }
  Print(line);
  return bus::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-drive: drive a running stance set. Publishes a velocity command "
      "(stance/motion_command: gait, forward/lateral speed in the heading frame, yaw rate, base "
      "height) at --rate Hz, which the estimator's walk (robot config motion crawl or trot, or "
      "its --motion) follows; sends a stop on exit. Exit: 0 clean, 1 --once found no reader, "
      "2 bad flags, 3 DDS setup."};
  bus::NodeOptions opt;
  opt.bus.identity = "driver";  // --security: its certificate and permissions
  bus::AddNodeOptions(app, opt);
  DriveOptions d;
  d.command.gait = Gait::kTrot;
  std::vector<std::string> gaits;
  for (const auto& [name, gait] : GaitNames()) gaits.push_back(name);
  app.add_option("--gait", d.gait, "Gait to run")->check(CLI::IsMember(gaits))->capture_default_str();
  app.add_option("--speed", d.command.forward_speed,
                 "Forward speed along the heading [m/s] (the planner clamps it to its max_speed)")
      ->capture_default_str();
  app.add_option("--lateral", d.command.lateral_speed, "Lateral speed, left positive [m/s]")
      ->capture_default_str();
  app.add_option("--yaw-rate", d.command.yaw_rate, "Yaw rate about world z [rad/s]")
      ->capture_default_str();
  app.add_option("--height", d.command.base_height,
                 "Base height above the ground [m]; 0: the robot's nominal height")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_option("--rate", d.rate, "Commands per second [Hz]")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_option("--duration", d.duration,
                 "Send for this long [s, wall clock], then stop (default: until SIGINT/SIGTERM); "
                 "with --once: how long to wait for a reader (default 5 s)")
      ->check(stance::cli::NonNegative());
  app.add_flag("--once", d.once,
               "Send one command, once a reader matched, and exit (no stop; an estimator with a "
               "--command-timeout stops the walk that long after it: give it --command-timeout 0)");
  bool no_stop = false;
  app.add_flag("--no-stop-on-exit", no_stop, "Do not send a stop on exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? bus::kExitOk : bus::kExitBadInput;
  }
  bus::SetLogIdentity(bus::InstanceName(opt, "drive"),
                      opt.verbose ? bus::LogLevel::kDebug : bus::LogLevel::kInfo);
  return bus::RunGuarded([&]() -> int {
    d.command.gait = GaitNames().at(d.gait);
    d.stop_on_exit = !no_stop && !d.once;
    Check(d);
    bus::BusOptions bo = opt.bus;
    bo.name = "stance/" + bus::InstanceName(opt, "drive");
    bus::Bus dds(bo);
    Driver driver(dds);
    char how[32] = "once";
    if (!d.once) std::snprintf(how, sizeof how, "%.1f Hz", d.rate);
    bus::Log(bus::LogLevel::kInfo, "driving on domain %d (%s): %s, %s", opt.bus.domain,
             opt.bus.transport.c_str(), Describe(d.command).c_str(), how);
    return d.once ? SendOnce(signals, driver, d) : SendAtRate(signals, driver, d);
  });
}
