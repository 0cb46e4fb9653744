// The in-process hand-off between the stages of one process (stance-controller,
// docs/launch.md, "Composition"): a stage's output reaches the readers of
// the stages beside it as a call on the writer's thread, the message itself,
// before it is written to DDS for everyone else (other processes, stance-spy,
// recordings). Fast DDS would deliver it on the same thread too, but only
// after serializing it, storing it in the writer's and the reader's history
// and deserializing it into the reader's sample, once per reader; and the
// output of a stage further down would wait for the writes of the stages
// before it to reach all their readers.
//
// What stays the same: every stage keeps its DDS participant, readers and
// writers; every sample still goes through the reader's callback and so its
// OwnerArbiter, so a stronger instance elsewhere (a hot swap out of the
// process, a standby) takes over exactly as before. The reader drops the
// DDS copies of a writer that hands its samples over (Reader::SkipCopiesOf).
//
// How it is wired: each stage's inputs are registered (MakeStageInput, when
// NodeOptions::handoff is set), and a StageOutput hands its samples to the
// inputs of its topic registered before it was made. stance-controller makes
// the stages from the last (actuation) to the first (the estimator), so
// every output finds its readers, and is linked before its stage's own
// readers exist, that is before it can write its first sample.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <typeinfo>
#include <vector>

#include "stance/bus/bus.hpp"

namespace stance::bus {

class Handoff {
 public:
  /// `reader` (a stage's input on `topic`) takes this process's samples of
  /// `topic` from the outputs made after this call.
  /// `dds`: the reader has a DDS entity (else Bus::MakeLocalReader's).
  template <class Msg>
  void AddInput(const std::string& topic, const Reader<Msg>& reader, const std::string& stage,
                bool dds = true) {
    std::lock_guard<std::mutex> lock(mutex_);
    inputs_.push_back({topic, &typeid(Msg), stage, dds, std::make_shared<Reader<Msg>>(reader)});
  }

  /// The first input on `topic` registered with a DDS reader, and its
  /// stage's name in `stage`; null when none is. A later input of the topic
  /// takes its samples from it (Reader::Feed): one DDS reader per topic and
  /// process, so a sample from another process wakes one thread here.
  template <class Msg>
  std::shared_ptr<const Reader<Msg>> FeederOf(const std::string& topic, std::string* stage) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Input& in : inputs_) {
      if (in.topic != topic || *in.type != typeid(Msg) || !in.dds) continue;
      *stage = in.stage;
      return std::static_pointer_cast<const Reader<Msg>>(in.reader);
    }
    return nullptr;
  }

  /// The inputs on `topic` registered so far, and the names of their stages
  /// appended to `stages` ("phase2, actuation").
  template <class Msg>
  std::vector<Reader<Msg>> InputsOf(const std::string& topic, std::string* stages = nullptr) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Reader<Msg>> found;
    for (const Input& in : inputs_) {
      if (in.topic != topic || *in.type != typeid(Msg)) continue;
      found.push_back(*static_cast<const Reader<Msg>*>(in.reader.get()));
      if (stages != nullptr) *stages += (stages->empty() ? "" : ", ") + in.stage;
    }
    return found;
  }

 private:
  struct Input {
    std::string topic;
    const std::type_info* type;
    std::string stage;
    bool dds;
    std::shared_ptr<const void> reader;  // a Reader<Msg>
  };
  mutable std::mutex mutex_;
  std::vector<Input> inputs_;
};

}  // namespace stance::bus
