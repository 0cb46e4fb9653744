// The first steps of a stage's input callbacks (stage_input.hpp).
#include "stance/bus/stage_input.hpp"

#include <cstdio>

namespace stance::bus {

bool StageInput::Admitted(TickGate::Verdict verdict, std::uint64_t tick, bool had,
                          std::uint64_t before, bool resynchronized) {
  switch (verdict) {
    case TickGate::Verdict::kStale:
      counters_.stale.fetch_add(1, std::memory_order_relaxed);
      return false;
    case TickGate::Verdict::kJump:
      if (counters_.tick_jumps.fetch_add(1, std::memory_order_relaxed) % 1000 == 0) {
        Log(LogLevel::kWarn, "%s: tick %llu refused, %llu ahead of the last taken (%llu)", name_,
            static_cast<unsigned long long>(tick),
            static_cast<unsigned long long>(tick - before), static_cast<unsigned long long>(before));
      }
      return false;
    case TickGate::Verdict::kTake:
      break;
  }
  if (resynchronized && had) {
    counters_.resyncs.fetch_add(1, std::memory_order_relaxed);
    Log(LogLevel::kWarn, "%s: following a new tick sequence from tick %llu (the last taken was %llu)",
        name_, static_cast<unsigned long long>(tick), static_cast<unsigned long long>(before));
  }
  return true;
}

bool StageInput::NotARepeat(const msg::TickHeader& header, std::int64_t taken_ns) {
  if (!filter_) return true;
  if (repeats_.IsRepeat(header)) {
    counters_.repeats.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  LogInputSwitch(repeats_, header, taken_ns);
  return true;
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

void LogOwnerSwitch(const char* topic, const OwnerRule::Switch& s, double takeover_ms) {
  const auto tick = static_cast<unsigned long long>(s.tick);
  switch (s.reason) {
    case OwnerRule::Switch::Reason::kStronger:
      Log(LogLevel::kInfo, "owner of %s: instance %u -> %u at tick %llu (stronger)", topic, s.from,
          s.to, tick);
      break;
    case OwnerRule::Switch::Reason::kSilent:
      Log(LogLevel::kInfo,
          "owner of %s: instance %u -> %u at tick %llu (silent for %.1f ms since its tick %llu "
          "was covered)",
          topic, s.from, s.to, tick, 1e-6 * static_cast<double>(s.silent_ns),
          static_cast<unsigned long long>(s.cover_tick));
      break;
    case OwnerRule::Switch::Reason::kLateInARow:
      Log(LogLevel::kInfo,
          "owner of %s: instance %u -> %u at tick %llu (late by %.1f ms %d times in a row)", topic,
          s.from, s.to, tick, takeover_ms, OwnerRule::kMaxCoversInARow);
      break;
  }
}

void LogOwnerCover(const char* topic, const OwnerRule::Cover& c, double takeover_ms) {
  Log(LogLevel::kInfo,
      "owner of %s: tick %llu taken from instance %u, %u had not sent it %.1f ms later (cover %d "
      "in a row; %u keeps the input)",
      topic, static_cast<unsigned long long>(c.tick), c.lender, c.owner, takeover_ms, c.in_a_row,
      c.owner);
}

std::string InputCounts(std::initializer_list<NamedReader> inputs) {
  std::string text;
  for (const NamedReader& r : inputs) {
    char part[128];
    std::snprintf(part, sizeof part, "%s%s %llu/%d", text.empty() ? "" : ", ", r.name,
                  static_cast<unsigned long long>(r.counters.samples.load()),
                  r.counters.most_matched_writers.load());
    text += part;
    if (const std::uint64_t handed = r.counters.handed.load(); handed > 0) {
      std::snprintf(part, sizeof part, " (%llu in-process)", static_cast<unsigned long long>(handed));
      text += part;
    }
  }
  return text;
}

}  // namespace stance::bus
