// A stage's output: its writer, the Republisher, and the last steps of every
// tick (the header stamped, written, counted, handed to the Republisher, the
// compute time added to the report), the same in every stage.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "stance/bus/bus.hpp"
#include "stance/bus/handoff.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/republisher.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/bus/stamps.hpp"

namespace stance::bus {

/// The output of stage `stage` on `topic` (ownership strength and instance
/// stamp: options.strength; re-sends: options' --republish-*). One tick:
/// Begin() when the stage starts on it, fill message(), Publish(). Under the
/// stage's lock (or on its one reader thread); allocation-free. With
/// options.handoff, the inputs of `topic` in this process registered before
/// it take its samples in-process (handoff.hpp).
template <class Msg>
class StageOutput {
 public:
  StageOutput(Bus& bus, StageReporter& report, const std::string& topic, Stage stage,
              const NodeOptions& options)
      : report_(report),
        stage_(stage),
        id_(static_cast<std::uint32_t>(options.strength)),
        writer_(bus.MakeWriter<Msg>(topic, options.strength)),
        again_(bus, writer_, topic, stage, options) {
    if (!options.handoff) return;
    std::string stages;
    local_ = options.handoff->template InputsOf<Msg>(topic, &stages);
    for (const Reader<Msg>& in : local_) {
      in.SkipCopiesOf(writer_.id());
      writer_.HandsTo(in.id());
    }
    if (!local_.empty()) {
      Log(LogLevel::kInfo, "%s: handed over in-process to %s", topic.c_str(), stages.c_str());
    }
  }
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
  /// Stamps it published, sends it (Send), hands it to the Republisher and
  /// adds the compute time, Begin() to the publish stamp.
  void Publish() {
    const std::int64_t sent = StampPublished(message_.header(), stage_);
    Send();
    again_.Sent(message_);
    report_.AddCompute(1e-3 * static_cast<double>(sent - taken_ns_));
  }
  /// Sends the last output again with a fresh publish stamp (counted in
  /// `outputs`), as a new sample: no compute time, not for the Republisher.
  /// (The Republisher's own re-sends go to DDS only: an in-process hand-off
  /// is not lost.)
  void Resend() {
    StampPublished(message_.header(), stage_);
    Send();
  }

  Msg& message() { return message_; }
  /// The readers of this process it hands its samples to (handoff.hpp).
  std::size_t handed_to() const { return local_.size(); }
  /// Readers of the output that are downstream stages (not watches).
  int downstream() const { return writer_.downstream(); }
  Republisher<Msg>& again() { return again_; }

 private:
  /// Writes message_ to DDS, unless every reader matched takes it in-process
  /// (nobody else would read it: no other process's stage, no stance-spy,
  /// no recording), then hands it to the in-process readers, whose stages
  /// run on it on this thread; counted in `outputs` when DDS or a reader in
  /// this process took it. Written first, so that a stage elsewhere gets it
  /// as early as without the hand-off.
  void Send() {
    bool sent = false;
    if (local_.empty() || writer_.others() > 0) sent = writer_.Write(message_);
    for (const Reader<Msg>& in : local_) {
      in.Deliver(message_);
      sent = true;
    }
    if (sent) report_.counters().outputs.fetch_add(1, std::memory_order_relaxed);
  }

  StageReporter& report_;
  Stage stage_;
  std::uint32_t id_;
  Writer<Msg> writer_;
  Republisher<Msg> again_;
  std::vector<Reader<Msg>> local_;  // the in-process readers, fixed at construction
  Msg message_;
  std::int64_t taken_ns_ = 0;
};

}  // namespace stance::bus
