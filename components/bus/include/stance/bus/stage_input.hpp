// A stage's inputs: the reader (MakeStageInput: one instance of the upstream
// stage chosen by an OwnerArbiter) and the first steps of its callback
// (StageInput: counted, tick admitted, re-sends dropped, a change of upstream
// instance logged), the same in every stage (docs/topics.md, "How stages
// pair their inputs").
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>

#include "stance/bus/bus.hpp"
#include "stance/bus/handoff.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/owner_arbiter.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/bus/stamps.hpp"
#include "stance/bus/tick_join.hpp"

namespace stance::bus {

/// After `repeats` took the input `header` (IsRepeat() false): when it came
/// from another instance of the upstream stage than the one before it
/// (RepeatFilter::switched_from()), one INFO line, "input from estimator:
/// instance 10 -> 5 at tick 927, taken at T ns" (T: CLOCK_MONOTONIC), when
/// this stage first used the new instance's output; nothing otherwise.
/// deploy/bench-set --failover reads these lines.
void LogInputSwitch(const RepeatFilter& repeats, const msg::TickHeader& header,
                    std::int64_t taken_ns);

/// The first steps of an input's callback, in this order: counted in
/// `inputs`; its tick admitted (a TickGate of its own, or its slot of the
/// stage's TickJoin): stale counted in `stale`, a jump in `tick_jumps` (the
/// first of each 1000 logged), a new tick sequence in `resyncs` (logged,
/// naming the input); for an input from another stage, a re-send of the
/// sample just taken, or that tick from another instance, counted in
/// `repeats` (RepeatFilter), and a change of the upstream instance logged
/// (LogInputSwitch). Take() says whether the stage goes on with the input.
/// Under the input's lock (the stage's, with a join); allocation-free.
class StageInput {
 public:
  /// An input whose repeated tick is new (the simulator's state: it repeats
  /// tick 0 until the chain answers), or that the stage judges itself.
  StageInput(StageCounters& counters, const char* name)
      : counters_(counters), name_(name), filter_(false), repeats_(Stage::kSimulator) {}
  /// An input from stage `upstream`: its re-sends are dropped.
  StageInput(StageCounters& counters, const char* name, Stage upstream)
      : counters_(counters), name_(name), filter_(true), repeats_(upstream) {}

  /// With the input's own TickGate.
  bool Take(const msg::TickHeader& header, std::int64_t taken_ns) {
    counters_.inputs.fetch_add(1, std::memory_order_relaxed);
    const bool had = gate_.have();
    const std::uint64_t before = gate_.last();
    const TickGate::Verdict v = gate_.Admit(header.tick());
    return Admitted(v, header.tick(), had, before, gate_.resynchronized()) &&
           NotARepeat(header, taken_ns);
  }
  /// With slot `slot` of the stage's `join` (TickJoin::Admit); the stage
  /// then puts the input into the join.
  template <std::size_t N>
  bool Take(TickJoin<N>& join, std::size_t slot, const msg::TickHeader& header,
            std::int64_t taken_ns) {
    counters_.inputs.fetch_add(1, std::memory_order_relaxed);
    const bool had = join.gate().have();
    const std::uint64_t before = join.gate().last();
    const TickGate::Verdict v = join.Admit(slot, header.tick());
    return Admitted(v, header.tick(), had, before, join.resynchronized()) &&
           NotARepeat(header, taken_ns);
  }
  const char* name() const { return name_; }

 private:
  /// Counts and logs what the gate said about `tick` (`had`, `before`: the
  /// gate's state before it); true to take it.
  bool Admitted(TickGate::Verdict verdict, std::uint64_t tick, bool had, std::uint64_t before,
                bool resynchronized);
  bool NotARepeat(const msg::TickHeader& header, std::int64_t taken_ns);

  StageCounters& counters_;
  const char* name_;
  bool filter_;
  RepeatFilter repeats_;
  TickGate gate_;
};

/// One INFO line for a change of owner of `topic`'s input, with its reason:
/// "owner of T: instance 10 -> 5 at tick 1630 (silent for 30.0 ms since
/// its tick 1627 was covered)".
void LogOwnerSwitch(const char* topic, const OwnerRule::Switch& s, double takeover_ms);
/// One INFO line when an instance starts covering for a late owner: "owner
/// of T: tick 1627 taken from instance 5, 10 had not sent it 3.0 ms later
/// (cover 1 in a row; 10 keeps the input)".
void LogOwnerCover(const char* topic, const OwnerRule::Cover& c, double takeover_ms);

/// A reader of a control topic written by `producer`, its samples chosen by
/// an OwnerArbiter (options.takeover_ms) before `callback` sees them: when a
/// standby or a hot swap's old and new instance write the topic too, the
/// stage takes one instance's output and changes instance only at a real
/// failure. Each change of owner and each cover is logged. With
/// options.handoff the reader is registered there (as stage
/// options.bus.identity's input), for this process's outputs made later.
template <class Msg>
Reader<Msg> MakeStageInput(Bus& bus, typename Reader<Msg>::Callback callback,
                           const std::string& topic, Stage producer, const NodeOptions& options) {
  auto arbiter = std::make_shared<OwnerArbiter<Msg>>(
      producer, options.takeover_ms, std::move(callback),
      [topic, takeover_ms = options.takeover_ms](const OwnerRule::Switch& s) {
        LogOwnerSwitch(topic.c_str(), s, takeover_ms);
      },
      [topic, takeover_ms = options.takeover_ms](const OwnerRule::Cover& c) {
        LogOwnerCover(topic.c_str(), c, takeover_ms);
      });
  bus.OnStop([arbiter] { arbiter->Stop(); });
  auto on_sample = [arbiter](const Msg& sample, std::int64_t taken_ns) {
    arbiter->OnSample(sample, taken_ns);
  };
  if (options.handoff) {
    std::string feeder_stage;
    if (auto feeder = options.handoff->template FeederOf<Msg>(topic, &feeder_stage)) {
      Reader<Msg> reader = bus.MakeLocalReader<Msg>(on_sample);
      feeder->Feed(reader);
      options.handoff->AddInput(topic, reader, options.bus.identity, false);
      Log(LogLevel::kInfo, "%s: %s takes it from %s's reader in-process", topic.c_str(),
          options.bus.identity.c_str(), feeder_stage.c_str());
      return reader;
    }
  }
  Reader<Msg> reader = bus.MakeReader<Msg>(on_sample, topic);
  if (options.handoff) options.handoff->AddInput(topic, reader, options.bus.identity);
  return reader;
}

/// "robot_state 1200/1, phase1 1199/2 (1199 in-process)": per input, the
/// samples its reader took (of them, those handed over in-process: Handoff)
/// and the most writers it matched at once (a stage's exit line: an
/// instance that never served shows which input never came, and whether its
/// reader had found a writer at all).
struct NamedReader {
  const char* name;
  const ReaderCounters& counters;
};
std::string InputCounts(std::initializer_list<NamedReader> inputs);

}  // namespace stance::bus
