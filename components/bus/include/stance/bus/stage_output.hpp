// A stage's output: its writer, the Republisher, and the last steps of every
// tick (the header stamped, written, counted, handed to the Republisher, the
// compute time added to the report), the same in every stage.
#pragma once

#include <cstdint>
#include <string>

#include "stance/bus/bus.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/republisher.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/bus/stamps.hpp"

namespace stance::bus {

/// The output of stage `stage` on `topic` (ownership strength and instance
/// stamp: options.strength; re-sends: options' --republish-*). One tick:
/// Begin() when the stage starts on it, fill message(), Publish(). Under the
/// stage's lock (or on its one reader thread); allocation-free.
template <class Msg>
class StageOutput {
 public:
  StageOutput(Bus& bus, StageReporter& report, const std::string& topic, Stage stage,
              const NodeOptions& options)
      : report_(report),
        stage_(stage),
        id_(static_cast<std::uint32_t>(options.strength)),
        writer_(bus.MakeWriter<Msg>(topic, options.strength)),
        again_(bus, writer_, topic, stage, options) {}
  StageOutput(const StageOutput&) = delete;
  StageOutput& operator=(const StageOutput&) = delete;

  /// The output answering `from` (the header of the input it is computed
  /// from), started at `taken_ns`: the header is `from` stamped as received
  /// by this stage then, and the report's last tick is its tick.
  Msg& Begin(const msg::TickHeader& from, std::int64_t taken_ns) {
    message_.header(from);
    StampReceived(message_.header(), stage_, taken_ns, id_);
    taken_ns_ = taken_ns;
    report_.counters().last_tick.store(from.tick(), std::memory_order_relaxed);
    return message_;
  }
  /// Stamps it published, writes it (counted in `outputs` when DDS took it),
  /// hands it to the Republisher and adds the compute time, Begin() to now.
  void Publish() {
    const std::int64_t sent = StampPublished(message_.header(), stage_);
    if (writer_.Write(message_)) report_.counters().outputs.fetch_add(1, std::memory_order_relaxed);
    again_.Sent(message_);
    report_.AddCompute(1e-3 * static_cast<double>(sent - taken_ns_));
  }
  /// Writes the last output again with a fresh publish stamp (counted in
  /// `outputs`), as a new sample: no compute time, not for the Republisher.
  void Resend() {
    StampPublished(message_.header(), stage_);
    if (writer_.Write(message_)) report_.counters().outputs.fetch_add(1, std::memory_order_relaxed);
  }

  Msg& message() { return message_; }
  /// Readers of the output that are downstream stages (not watches).
  int downstream() const { return writer_.downstream(); }
  Republisher<Msg>& again() { return again_; }

 private:
  StageReporter& report_;
  Stage stage_;
  std::uint32_t id_;
  Writer<Msg> writer_;
  Republisher<Msg> again_;
  Msg message_;
  std::int64_t taken_ns_ = 0;
};

}  // namespace stance::bus
