// Shared node plumbing: flags, signals, logging, stage reports, exit codes.
#include "stance/bus/node.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <nlohmann/json.hpp>
#include <unistd.h>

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
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--republish-on-release", o.republish_on_release,
               "Also re-send it as soon as the output topic's readers release a silent owner "
               "(watches the topic with a reader of its own; needs a QoS with a deadline or "
               "manual liveliness, deploy/qos/stance_failover.xml)");
}

std::string InstanceName(const NodeOptions& o, const char* stage) {
  return o.name.empty() ? std::string(stage) + "#" + std::to_string(o.strength) : o.name;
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

// ---- logging ----

namespace {
std::mutex& LogMutex() {
  static std::mutex m;
  return m;
}
std::string& LogName() {
  static std::string name = "stance";
  return name;
}
LogLevel& LogThreshold() {
  static LogLevel level = LogLevel::kInfo;
  return level;
}
// Log lines that could not be written (stderr is the stage's log file; a full
// disk or a failing device makes the write fail). Counted, never fatal: the
// stage goes on controlling the robot. The next line that gets through is
// preceded by one saying how many were lost, and the exit counters
// (ReportJson) carry the total.
std::uint64_t g_log_lost = 0;      // under LogMutex
std::uint64_t g_log_told = 0;      // lost lines already reported in the log
int g_log_errno = 0;               // of the last failed write
std::atomic<std::uint64_t> g_log_lost_total{0};
const char* LevelName(LogLevel l) {
  switch (l) {
    case LogLevel::kDebug:
      return "DEBUG";
    case LogLevel::kInfo:
      return "INFO";
    case LogLevel::kWarn:
      return "WARN";
    case LogLevel::kError:
      return "ERROR";
  }
  return "?";
}
}  // namespace

void SetLogIdentity(const std::string& name, LogLevel level) {
  std::lock_guard<std::mutex> lock(LogMutex());
  LogName() = name;
  LogThreshold() = level;
}

void Log(LogLevel level, const char* format, ...) {
  if (level < LogThreshold()) return;
  char text[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  tm local;
  localtime_r(&ts.tv_sec, &local);
  char when[32];
  std::strftime(when, sizeof when, "%H:%M:%S", &local);
  std::lock_guard<std::mutex> lock(LogMutex());
  if (g_log_lost > g_log_told) {
    const int n = std::fprintf(stderr, "%s.%06ld %s ERROR %llu log line(s) before this one were "
                               "lost: writing the log (stderr) failed: %s\n",
                               when, ts.tv_nsec / 1000, LogName().c_str(),
                               static_cast<unsigned long long>(g_log_lost - g_log_told),
                               std::strerror(g_log_errno));
    if (n >= 0 && std::fflush(stderr) == 0) {
      g_log_told = g_log_lost;
    } else {
      std::clearerr(stderr);
    }
  }
  errno = 0;
  const int n = std::fprintf(stderr, "%s.%06ld %s %s %s\n", when, ts.tv_nsec / 1000,
                             LogName().c_str(), LevelName(level), text);
  if (n < 0 || std::fflush(stderr) != 0 || std::ferror(stderr) != 0) {
    g_log_errno = errno != 0 ? errno : EIO;
    ++g_log_lost;
    g_log_lost_total.store(g_log_lost, std::memory_order_relaxed);
    std::clearerr(stderr);
  }
}

void LogInputSwitch(const RepeatFilter& repeats, const msg::TickHeader& header,
                    std::int64_t taken_ns) {
  if (repeats.switched_from() == 0) return;
  const Stage upstream = repeats.upstream();
  Log(LogLevel::kInfo, "input from %s: instance %u -> %u at tick %llu, taken at %lld ns",
      ToString(upstream), repeats.switched_from(),
      header.instance()[static_cast<std::size_t>(upstream)],
      static_cast<unsigned long long>(header.tick()), static_cast<long long>(taken_ns));
}

// ---- stage report ----

StageReporter::StageReporter(Bus& bus, Stage stage, const NodeOptions& options)
    : stage_(stage), options_(options), writer_(bus.MakeWriter<msg::StageReport>()) {}

void StageReporter::AddCompute(double us) {
  std::lock_guard<std::mutex> lock(mutex_);
  window_.Add(us);
}

msg::StageReport StageReporter::Fill() {
  msg::StageReport r;
  r.stage(static_cast<std::uint32_t>(stage_));
  r.instance(static_cast<std::uint32_t>(options_.strength));
  r.pid(static_cast<std::int32_t>(::getpid()));
  r.last_tick(counters_.last_tick.load());
  r.inputs(counters_.inputs.load());
  r.outputs(counters_.outputs.load());
  r.stale(counters_.stale.load());
  r.mismatched(counters_.mismatched.load());
  r.failures(counters_.failures.load());
  r.fallbacks(counters_.fallbacks.load());
  r.safe(counters_.safe.load());
  LatencySummary s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    s = window_.Summarize();
  }
  r.compute_median_us(s.median);
  r.compute_p99_us(s.p99);
  r.compute_max_us(s.max);
  const std::string name = InstanceName(options_, ToString(stage_));
  for (std::size_t i = 0; i < r.name().size() && i < name.size(); ++i) {
    r.name()[i] = static_cast<std::uint8_t>(name[i]);
  }
  r.rejected(counters_.rejected.load());
  r.tick_jumps(counters_.tick_jumps.load());
  r.resyncs(counters_.resyncs.load());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < r.last_reject_reason().size() && last_reason_[i] != 0; ++i) {
      r.last_reject_reason()[i] = static_cast<std::uint8_t>(last_reason_[i]);
    }
  }
  return r;
}

void StageReporter::Rejected(const char* reason, std::uint64_t tick) {
  if (reason == nullptr) reason = "unknown";
  counters_.rejected.fetch_add(1, std::memory_order_relaxed);
  // The key: the field the reason names, "M" of "M: non-finite entry".
  char key[kReasonChars] = {};
  std::size_t k = 0;
  while (k + 1 < kReasonChars && reason[k] != 0 && reason[k] != ':' && reason[k] != '[') {
    key[k] = reason[k];
    ++k;
  }
  std::uint64_t count = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::snprintf(last_reason_, sizeof last_reason_, "%s", reason);
    ReasonCount* slot = &reasons_[kReasonSlots];  // "other"
    for (std::size_t i = 0; i < kReasonSlots; ++i) {
      if (reasons_[i].count == 0) {
        std::memcpy(reasons_[i].key, key, sizeof key);
        slot = &reasons_[i];
        break;
      }
      if (std::strncmp(reasons_[i].key, key, kReasonChars) == 0) {
        slot = &reasons_[i];
        break;
      }
    }
    if (slot == &reasons_[kReasonSlots] && slot->key[0] == 0) {
      std::snprintf(slot->key, sizeof slot->key, "other");
    }
    count = ++slot->count;
  }
  if (count == 1 || count % 1000 == 0) {
    Log(LogLevel::kWarn, "tick %llu: input refused: %s (%llu so far for %s)",
        static_cast<unsigned long long>(tick), reason, static_cast<unsigned long long>(count),
        key);
  }
}

bool AdmitTick(TickGate& gate, std::uint64_t tick, StageCounters& counters, const char* input) {
  const std::uint64_t before = gate.last();
  const bool had = gate.have();
  switch (gate.Admit(tick)) {
    case TickGate::Verdict::kStale:
      counters.stale.fetch_add(1, std::memory_order_relaxed);
      return false;
    case TickGate::Verdict::kJump:
      if (counters.tick_jumps.fetch_add(1, std::memory_order_relaxed) % 1000 == 0) {
        Log(LogLevel::kWarn, "%s: tick %llu refused, %llu ahead of the last taken (%llu)", input,
            static_cast<unsigned long long>(tick),
            static_cast<unsigned long long>(tick - before), static_cast<unsigned long long>(before));
      }
      return false;
    case TickGate::Verdict::kTake:
      break;
  }
  if (gate.resynchronized() && had) {
    counters.resyncs.fetch_add(1, std::memory_order_relaxed);
    Log(LogLevel::kWarn, "%s: following a new tick sequence from tick %llu (the last taken was %llu)",
        input, static_cast<unsigned long long>(tick), static_cast<unsigned long long>(before));
  }
  return true;
}

msg::StageReport StageReporter::Publish() {
  msg::StageReport r = Fill();
  writer_.Write(r);
  return r;
}

std::string StageReporter::Json() {
  const msg::StageReport r = Fill();
  nlohmann::json j;
  j["stage"] = ToString(stage_);
  j["instance"] = InstanceName(options_, ToString(stage_));
  j["strength"] = options_.strength;
  j["last_tick"] = r.last_tick();
  j["inputs"] = r.inputs();
  j["outputs"] = r.outputs();
  j["stale"] = r.stale();
  j["repeats"] = counters_.repeats.load();
  j["mismatched"] = r.mismatched();
  j["failures"] = r.failures();
  j["fallbacks"] = r.fallbacks();
  j["safe"] = r.safe();
  j["rejected"] = r.rejected();
  nlohmann::json by_reason = nlohmann::json::object();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const ReasonCount& c : reasons_) {
      if (c.count > 0) by_reason[c.key] = c.count;
    }
    j["last_reject_reason"] = last_reason_;
  }
  j["rejected_by_reason"] = by_reason;
  j["tick_jumps"] = r.tick_jumps();
  j["resyncs"] = r.resyncs();
  j["log_lines_lost"] = g_log_lost_total.load(std::memory_order_relaxed);
  j["compute_us"] = {{"median", r.compute_median_us()},
                     {"p99", r.compute_p99_us()},
                     {"max", r.compute_max_us()},
                     {"window_ticks", window_.size()}};
  return j.dump();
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
  } catch (const BusError& e) {
    Log(LogLevel::kError, "DDS: %s", e.what());
    return kExitDds;
  } catch (const std::exception& e) {
    Log(LogLevel::kError, "%s", e.what());
    return kExitFailure;
  }
}

}  // namespace stance::bus
