// The nodes' log: one line per event on stderr (the stage's log file),
// "12:00:01.234567 phase1#10 WARN message". Thread-safe; a line that cannot
// be written is counted, never fatal (the stage goes on controlling the
// robot), and the next line that gets through says how many were lost.
#pragma once

#include <cstdint>
#include <string>

namespace stance::bus {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };
/// Names the node in every line; lines below `level` are dropped.
void SetLogIdentity(const std::string& name, LogLevel level);
/// printf-style; one line on stderr: "12:00:01.234567 phase1#10 WARN message".
void Log(LogLevel level, const char* format, ...) __attribute__((format(printf, 2, 3)));
/// Lines that could not be written so far (the exit counters' log_lines_lost).
std::uint64_t LogLinesLost();

}  // namespace stance::bus
