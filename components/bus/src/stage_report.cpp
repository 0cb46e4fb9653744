// Stage reports (stage_report.hpp): the counters, compute times and refusal
// reasons of a stage, on stance/stage_report and in its exit line.
#include "stance/bus/stage_report.hpp"

#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "stance/bus/log.hpp"

namespace stance::bus {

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
  j["log_lines_lost"] = LogLinesLost();
  j["compute_us"] = {{"median", r.compute_median_us()},
                     {"p99", r.compute_p99_us()},
                     {"max", r.compute_max_us()},
                     {"window_ticks", window_.size()}};
  return j.dump();
}

}  // namespace stance::bus
