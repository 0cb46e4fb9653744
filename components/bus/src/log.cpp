// The nodes' log lines (log.hpp).
#include "stance/bus/log.hpp"

#include <atomic>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>

namespace stance::bus {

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

std::uint64_t LogLinesLost() { return g_log_lost_total.load(std::memory_order_relaxed); }

}  // namespace stance::bus
