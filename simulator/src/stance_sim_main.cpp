// stance-sim: the simulator process. The Simbody world of a robot config on
// the bus: publishes RobotState (stance/robot_state) and steps with
// JointCommand (stance/joint_command), in lockstep or on a 1 kHz wall clock,
// measures the run and the chain's latencies (docs/sim-node.md).
//
// Writes: progress lines on stderr (one per simulated second), one JSON
//         summary line on stdout (and --summary FILE), --telemetry FILE.csv.
// Exit:   0 the run finished and the robot stood; 4 it finished but the robot
//         fell, went out of bounds or the controller was lost; 1 runtime
//         failure (diverged, no controller at start, interrupted by a
//         signal); 2 bad input (flags, config, model); 3 DDS setup.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/node.hpp"
#include "stance/sim/sim_node.hpp"
#include "stance/config/stand_config.hpp"

namespace {

using stance::bus::InputError;
using stance::bus::Log;
using stance::bus::LogLevel;

// The summary file is made at the start, filled with spaces (not JSON yet:
// a reader sees no summary while the run lasts), so that its blocks are
// allocated: a disk that fills up during the run still takes the summary,
// written over them at the end without truncating first (docs/robustness.md,
// "Faults"). 64 KiB: a summary is a few KiB.
constexpr std::size_t kSummaryReserve = 64 * 1024;

std::string Errno(int err) { return std::strerror(err != 0 ? err : EIO); }

void ReserveFile(const std::string& path, std::size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot create the summary file: " + Errno(errno));
  const std::string blank(8192, ' ');
  std::size_t left = size;
  int err = 0;
  while (left > 0 && err == 0) {
    const ssize_t n = ::write(fd, blank.data(), std::min(left, blank.size()));
    if (n <= 0) {
      err = n < 0 ? errno : EIO;
    } else {
      left -= static_cast<std::size_t>(n);
    }
  }
  if (err == 0 && ::fsync(fd) != 0 && errno != EINVAL) err = errno;
  ::close(fd);
  if (err != 0) {
    throw std::runtime_error(path + ": cannot reserve " + std::to_string(size) +
                             " bytes for the summary: " + Errno(err));
  }
}

// Writes text (and a newline) over the reserved file, then cuts it to length.
void WriteReserved(const std::string& path, const std::string& text) {
  const std::string data = text + "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot write the summary file: " + Errno(errno));
  std::size_t off = 0;
  int err = 0;
  while (off < data.size() && err == 0) {
    const ssize_t n = ::pwrite(fd, data.data() + off, data.size() - off, static_cast<off_t>(off));
    if (n <= 0) {
      err = n < 0 ? errno : EIO;
    } else {
      off += static_cast<std::size_t>(n);
    }
  }
  if (err == 0 && ::ftruncate(fd, static_cast<off_t>(data.size())) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) throw std::runtime_error(path + ": writing the summary failed: " + Errno(err));
}

/// stance-sim's own flags (besides the node's).
struct SimCommandLine {
  std::string robot = stance::config::DefaultConfigPath();
  std::string timing = "lockstep";
  double duration = -1.0;
  std::string motion;
  stance::sim::SimNodeOptions options;
  std::string telemetry, summary_path;
};

void AddSimOptions(CLI::App& app, SimCommandLine& c) {
  app.add_option("--robot", c.robot, "Robot / stand config (JSON, docs/stand-config.md)")
      ->capture_default_str();
  app.add_option("--timing", c.timing,
                 "lockstep: wait for command k before stepping; realtime: step on a 1/h wall "
                 "clock and count late commands")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--duration", c.duration, "Simulated time [s] (default: the robot config's)")
      ->check(stance::cli::Positive());
  app.add_option("--motion", c.motion,
                 "Override the config's desired motion: stand, sway, crawl or trot (the walking "
                 "criteria judge a walk)")
      ->check(CLI::IsMember(stance::config::MotionTypeNames()));
  app.add_option("--command-timeout-ms", c.options.command_timeout_ms,
                 "Lockstep: how long to wait for command k before stepping with zero torque")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--max-missed", c.options.max_missed,
                 "Ticks in a row without a new command (realtime: neither in time nor "
                 "late) after which the controller is lost (run ends)")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--start-timeout", c.options.start_timeout,
                 "Seconds to wait for the command of tick 0 (discovery of the whole chain)")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--lockstep-rt-pause", c.options.lockstep_rt_pause,
                 "Lockstep: idle this fraction of each tick's wall time before the next state; "
                 "default (-1): automatic, enough to keep a SCHED_FIFO set under the kernel's RT "
                 "throttling limit (sched_rt_runtime_us), which otherwise stalls it ~50 ms a second")
      ->check(CLI::Range(-1.0, 10.0))
      ->capture_default_str();
  app.add_option("--lockstep-max-rtf", c.options.lockstep_max_rtf,
                 "Lockstep: never faster than this many times real time (0: as fast as the "
                 "controller answers); stance-launch sets 1 for runs with --kill, --freeze, "
                 "--swap or --restart")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_option("--state-resend-ms", c.options.state_resend_ms,
                 "Lockstep: re-publish state k this often while command k has not come (0: "
                 "off), for a lossy link; counted in the summary (state_resends, resent_ticks)")
      ->capture_default_str();
  app.add_option("--telemetry", c.telemetry, "Write per-tick telemetry to this CSV file");
  app.add_option("--summary", c.summary_path, "Also write the JSON summary to this file");
}

/// Runs the simulation, with signals and the 1 Hz stage report watched on
/// their own thread, off the tick path.
stance::sim::SimSummary RunWatched(stance::sim::SimNode& sim, stance::bus::Signals& signals) {
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    auto last = std::chrono::steady_clock::now();
    while (!done.load() && !signals.stop_requested()) {
      if (signals.Wait(0.1) != 0) {
        Log(LogLevel::kInfo, "signal received: stopping");
        break;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now - last >= std::chrono::seconds(1)) {
        last = now;
        sim.PublishReport();
      }
    }
  });
  stance::sim::SimSummary summary;
  try {
    summary = sim.Run([&] { return signals.stop_requested(); });
  } catch (...) {
    done.store(true);
    watcher.join();
    throw;
  }
  done.store(true);
  watcher.join();
  return summary;
}

/// Writes the telemetry CSV when asked for; returns the files that could
/// not be written (a JSON array, for the summary), each also logged.
nlohmann::json WriteTelemetry(const stance::sim::SimNode& sim, const std::string& telemetry) {
  nlohmann::json write_errors = nlohmann::json::array();
  if (telemetry.empty()) return write_errors;
  try {
    sim.WriteTelemetryCsv(telemetry);
  } catch (const std::runtime_error& e) {
    // A partial CSV is of no use and holds the space the summary may need.
    const bool removed = std::remove(telemetry.c_str()) == 0;
    Log(LogLevel::kError, "%s; the telemetry is lost%s", e.what(),
        removed ? " (the partial file was removed)" : "");
    write_errors.push_back({{"file", telemetry}, {"error", e.what()},
                            {"partial_removed", removed}});
  }
  return write_errors;
}

/// The node's body: the run, its telemetry and summary; returns the exit code.
int RunSimulator(const stance::bus::NodeOptions& node, SimCommandLine& c,
                 stance::bus::Signals& signals) {
  stance::sim::SimNodeOptions& options = c.options;
  const std::string name = stance::bus::InstanceName(node, "simulator");
  options.node = node;
  options.timing =
      c.timing == "realtime" ? stance::sim::Timing::kRealtime : stance::sim::Timing::kLockstep;
  options.duration = c.duration;
  if (!c.motion.empty()) options.motion = stance::config::MotionTypeNames().at(c.motion);

  stance::config::StandConfig config;
  try {
    config = stance::config::LoadStandConfigFile(c.robot);
  } catch (const stance::config::ConfigError& e) {
    throw InputError(std::string("--robot: ") + e.what());
  }
  stance::bus::BusOptions bus_options = node.bus;
  bus_options.name = "stance/" + name;
  stance::bus::Bus bus(bus_options);
  stance::sim::SimNode sim(config, bus, options);
  for (const std::string& w : sim.model().description().warnings) {
    Log(LogLevel::kWarn, "%s", w.c_str());
  }
  Log(LogLevel::kInfo,
      "%s (%s): %ld joints, %ld feet, %.2f kg, nominal height %.4f m; %ld ticks, %s, "
      "domain %d, %s transport",
      sim.model().name().c_str(), config.source.c_str(), static_cast<long>(sim.model().nq()),
      static_cast<long>(sim.model().num_feet()), sim.model().total_mass(),
      sim.nominal_height(), sim.planned_ticks(), c.timing.c_str(), node.bus.domain,
      node.bus.transport.c_str());

  if (!c.summary_path.empty()) ReserveFile(c.summary_path, kSummaryReserve);
  const stance::sim::SimSummary summary = RunWatched(sim, signals);
  sim.PublishReport();
  bus.Stop();

  // What could not be written is said in the log and in the summary; the run's
  // verdict stands (the robot was controlled all the same).
  const nlohmann::json write_errors = WriteTelemetry(sim, c.telemetry);
  nlohmann::json j = nlohmann::json::parse(stance::sim::ToJson(summary));
  j["write_errors"] = write_errors;
  const nlohmann::json report = nlohmann::json::parse(sim.ReportJson(), nullptr, false);
  j["log_lines_lost"] = report.is_object() ? report.value("log_lines_lost", std::uint64_t{0})
                                           : std::uint64_t{0};
  const std::string json = j.dump();
  if (!c.summary_path.empty()) WriteReserved(c.summary_path, json);
  std::printf("%s\n", json.c_str());
  std::fflush(stdout);
  Log(LogLevel::kInfo, "report %s", sim.ReportJson().c_str());
  const int code = stance::sim::ExitCode(summary.verdict);
  Log(code == 0 ? LogLevel::kInfo : LogLevel::kWarn, "%s%s%s (exit %d)",
      stance::sim::ToString(summary.verdict), summary.reason.empty() ? "" : ": ",
      summary.reason.c_str(), code);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  // First, before any thread exists: every thread inherits the blocked mask.
  stance::bus::Signals signals;

  CLI::App app{
      "stance-sim: the Simbody simulator process of the stance component set. Publishes "
      "stance/robot_state, steps with stance/joint_command (docs/sim-node.md)."};
  stance::bus::NodeOptions node;
  node.bus.identity = "sim";  // --security: its certificate and permissions
  stance::bus::AddNodeOptions(app, node);
  SimCommandLine c;
  AddSimOptions(app, c);
  return stance::bus::RunNode(app, argc, argv, node, "simulator",
                              [&]() -> int { return RunSimulator(node, c, signals); });
}
