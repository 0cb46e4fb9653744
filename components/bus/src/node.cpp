// Shared node plumbing (node.hpp, node_options.hpp): flags, signals, the main
// loop, exit codes.
#include "stance/bus/node.hpp"

#include "stance/core/cli_checks.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <limits>

namespace stance::bus {

void AddNodeOptions(CLI::App& app, NodeOptions& o) {
  app.set_config("--config", "", "Read options from an INI/TOML file (`flag = value` lines)");
  app.add_option("--domain", o.bus.domain, "DDS domain id (0..232)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--qos", o.bus.qos_file,
                 "Fast DDS XML profiles file (default: $FASTRTPS_DEFAULT_PROFILES_FILE, else "
                 "qos/stance_profiles.xml of share/stance: deploy/qos/ in the source tree)");
  app.add_option("--transport", o.bus.transport,
                 "Participant profile: shm (one host) or udp (across hosts)")
      ->capture_default_str();
  app.add_option("--strength", o.strength,
                 "Ownership strength of this instance's writers (higher wins); also its id")
      ->check(CLI::Range(0, 1 << 30))
      ->capture_default_str();
  app.add_option("--name", o.name, "Instance name in logs and reports (default <stage>#<strength>)");
  app.add_option("--security", o.bus.security_dir,
                 "DDS Security: the folder `deploy/stance-security init DIR` made; the node "
                 "authenticates with --identity's certificate, encrypts, and may only use the "
                 "topics its signed permissions grant (docs/security.md). Bad files: exit 3");
  auto* identity = app.add_option("--identity", o.bus.identity,
                                  "With --security: the identity (a folder of DIR) to join as");
  if (!o.bus.identity.empty()) identity->capture_default_str();
  app.add_option("--takeover-ms", o.takeover_ms,
                 "How long an input waits for its owner's sample of a tick that another "
                 "instance of the upstream stage has sent, before it takes that one (failover)")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_flag("--verbose,-v", o.verbose, "Log debug lines");
}

void AddRepublishOption(CLI::App& app, NodeOptions& o) {
  app.add_option("--republish-ms", o.republish_ms,
                 "Re-send the last output once after this long without a newer one, so a "
                 "standby's output for the tick in flight gets through after a failover; must "
                 "exceed the QoS deadline (0: never; deploy/sets/local-failover.json uses 4.8)")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_flag("--republish-on-release", o.republish_on_release,
               "Also re-send it as soon as the output topic's readers release a silent owner "
               "(watches the topic with a reader of its own; needs a QoS with a deadline or "
               "manual liveliness, deploy/qos/stance_failover.xml)");
}

void AddStageOptions(CLI::App& app, NodeOptions& o, const char* identity) {
  o.bus.identity = identity;
  AddNodeOptions(app, o);
  AddRepublishOption(app, o);
}

std::string InstanceName(const NodeOptions& o, const char* stage) {
  return o.name.empty() ? std::string(stage) + "#" + std::to_string(o.strength) : o.name;
}

BusOptions ParticipantOptions(const NodeOptions& o, const char* stage) {
  BusOptions b = o.bus;
  b.name = "stance/" + InstanceName(o, stage);
  return b;
}

// ---- signals ----

namespace {
sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

Signals::Signals() {
  const sigset_t set = StopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int Signals::Wait(double seconds) {
  if (stop_.load()) return SIGTERM;
  const sigset_t set = StopSignals();
  // Short slices, so RequestStop() from another thread is seen quickly.
  double left = seconds;
  while (left > 0.0) {
    const double slice = left < 0.05 ? left : 0.05;
    timespec ts;
    ts.tv_sec = static_cast<time_t>(slice);
    ts.tv_nsec = static_cast<long>((slice - static_cast<double>(ts.tv_sec)) * 1e9);
    const int sig = sigtimedwait(&set, nullptr, &ts);
    if (sig > 0) {
      stop_.store(true);
      return sig;
    }
    if (stop_.load()) return SIGTERM;
    left -= slice;
  }
  return 0;
}

void ServeUntilStopped(Signals& signals, StageReporter& report,
                       const std::function<int()>& output_matched,
                       const std::function<std::int64_t()>& poll) {
  constexpr std::int64_t kReportNs = 1'000'000'000, kLongestSleepNs = 50'000'000;
  constexpr std::int64_t kNotServingWarnNs = 5'000'000'000;
  bool serving = false, matched = false, warned = false;
  std::uint64_t outputs_at_match = 0;
  std::int64_t now = NowNs();
  const std::int64_t warn_at = now + kNotServingWarnNs;
  std::int64_t next_report = now + kReportNs;
  std::int64_t next_poll = poll ? now : std::numeric_limits<std::int64_t>::max();
  for (;;) {
    const std::int64_t wake = std::min({next_report, next_poll, now + kLongestSleepNs});
    if (signals.Wait(1e-9 * static_cast<double>(std::max<std::int64_t>(wake - now, 0))) != 0) break;
    now = NowNs();
    if (poll && now >= next_poll) {
      next_poll = poll();
      now = NowNs();
    }
    if (now >= next_report) {
      report.Publish();
      next_report = now + kReportNs;
    }
    if (serving) continue;
    const std::uint64_t outputs = report.counters().outputs.load(std::memory_order_relaxed);
    const int readers = output_matched();
    if (!matched && readers > 0) {
      matched = true;
      outputs_at_match = outputs;
    } else if (matched && outputs > outputs_at_match) {
      serving = true;
      Log(LogLevel::kInfo, "serving: output matched by %d reader(s), %llu outputs written", readers,
          static_cast<unsigned long long>(outputs));
    }
    const std::uint64_t inputs = report.counters().inputs.load(std::memory_order_relaxed);
    if (!serving && !warned && now >= warn_at && inputs > 0) {
      // Inputs arrive but nothing is served: a reader or writer of this
      // stage was not matched, or one of its inputs never comes.
      warned = true;
      Log(LogLevel::kWarn,
          "not serving after %.0f s: %llu inputs taken, %llu outputs written, output matched by %d "
          "reader(s)",
          1e-9 * static_cast<double>(kNotServingWarnNs), static_cast<unsigned long long>(inputs),
          static_cast<unsigned long long>(outputs), readers);
    }
  }
}

int RunNode(CLI::App& app, int argc, char** argv, const NodeOptions& options, const char* stage,
            const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  SetLogIdentity(InstanceName(options, stage), options.verbose ? LogLevel::kDebug : LogLevel::kInfo);
  return RunGuarded(body);
}

int RunGuarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    Log(LogLevel::kError, "%s", e.what());
    return kExitBadInput;
  } catch (const BusInputError& e) {
    Log(LogLevel::kError, "%s", e.what());
    return kExitBadInput;
  } catch (const BusError& e) {
    Log(LogLevel::kError, "DDS: %s", e.what());
    return kExitDds;
  } catch (const std::exception& e) {
    Log(LogLevel::kError, "%s", e.what());
    return kExitFailure;
  }
}

}  // namespace stance::bus
