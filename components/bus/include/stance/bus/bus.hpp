// The DDS side of a stance node: one participant, typed writers and readers
// of the topics in idl/stance.idl, with every QoS setting taken from the
// Fast DDS XML profiles file (deploy/qos/stance_profiles.xml):
//
//   participant profiles  "shm" (shared memory only: one host)
//                         "udp" (UDPv4 only: across hosts / network namespaces)
//   topic profiles        one data writer and one data reader profile per
//                         topic, named after the topic's short name
//                         ("robot_state", "contact_problem", ...)
//
// Ownership is EXCLUSIVE on the control topics (the profiles say so); a
// writer's strength comes from the node's --strength flag, so a standby or a
// hot-swapped instance with a higher strength takes over (docs/topics.md).
//
// Reader callbacks run on Fast DDS's receive thread, one sample at a time,
// into a preallocated sample: a stage does its work inside the callback and
// writes its output from there, which keeps one thread hop per stage. In a
// composed process (handoff.hpp) a callback may also run on the thread of a
// writer of the same process (Reader::Deliver) or of the topic's first
// reader there (Reader::Feed).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "stance/bus/stamps.hpp"
#include "stance/msg/stance.h"
#include "stance/msg/stancePubSubTypes.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class DataWriter;
class DataReader;
}  // namespace eprosima::fastdds::dds

namespace stance::bus {

/// DDS setup failed (profile not found, entity not created, ...); what() says which.
class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The setup failed for a value the user gave (a --transport the profiles
/// file has no participant profile for): the programs exit 2, as for a bad
/// flag, where other BusErrors exit 3.
class BusInputError : public BusError {
 public:
  using BusError::BusError;
};

/// Topic names and the XML profile of each message type.
template <class Msg>
struct TopicOf;
#define STANCE_TOPIC(Type, topic_name, profile_name)                  \
  template <>                                                         \
  struct TopicOf<msg::Type> {                                         \
    using PubSubType = msg::Type##PubSubType;                         \
    static constexpr const char* kDefaultTopic = topic_name;          \
    static constexpr const char* kProfile = profile_name;             \
  }
STANCE_TOPIC(RobotState, "stance/robot_state", "robot_state");
STANCE_TOPIC(ContactProblem, "stance/contact_problem", "contact_problem");
STANCE_TOPIC(JointCommand, "stance/joint_command", "joint_command");
STANCE_TOPIC(StageReport, "stance/stage_report", "stage_report");
STANCE_TOPIC(MotionCommand, "stance/motion_command", "motion_command");
#undef STANCE_TOPIC
/// ContactSolution travels on two topics; both share the "contact_solution" profiles.
template <>
struct TopicOf<msg::ContactSolution> {
  using PubSubType = msg::ContactSolutionPubSubType;
  static constexpr const char* kDefaultTopic = "stance/phase1_solution";
  static constexpr const char* kProfile = "contact_solution";
};
inline constexpr const char* kPhase1Topic = "stance/phase1_solution";
inline constexpr const char* kPhase2Topic = "stance/phase2_solution";

/// What DDS discovery reported (BusOptions::on_discovery).
struct DiscoveryEvent {
  enum class Kind { kParticipant, kWriter, kReader };
  Kind kind = Kind::kParticipant;
  bool alive = true;         ///< false: removed, dropped (lease expired)
  std::string participant;   ///< GUID prefix of the participant, hex
  std::string name;          ///< participant name (kParticipant only)
  std::string topic, type;   ///< kWriter / kReader
};

struct BusOptions {
  int domain = 0;
  /// Fast DDS XML profiles file; empty: $FASTRTPS_DEFAULT_PROFILES_FILE if set,
  /// else qos/stance_profiles.xml of the data folder (core/data_files.hpp: the
  /// repository's deploy/qos/ from a build tree, share/stance/qos/ installed).
  std::string qos_file;
  /// Participant profile: "shm" or "udp" (or any profile in the file).
  std::string transport = "shm";
  /// Participant name, shown by discovery tools ("stance/phase1#10").
  std::string name = "stance";
  /// DDS Security (docs/security.md): the folder deploy/stance-security
  /// init made; empty: no security. The participant then authenticates as
  /// `identity` (a sub-folder: sim, estimator, phase1, phase2, actuation,
  /// driver, observer), joins only participants of the same CAs, encrypts
  /// what it sends, and may only create the writers and readers its signed
  /// permissions allow (a refused one throws BusError naming the file).
  std::string security_dir;
  std::string identity;
  /// Called on Fast DDS's thread for every participant, writer and reader
  /// discovered or lost on the domain (stance-spy); empty: not listened to.
  std::function<void(const DiscoveryEvent&)> on_discovery;
};

/// Counters a reader keeps; read from any thread.
struct ReaderCounters {
  std::atomic<std::uint64_t> samples{0};
  std::atomic<std::uint64_t> deadline_missed{0};
  std::atomic<std::uint64_t> lost{0};
  std::atomic<int> alive_writers{0};
  std::atomic<int> matched_writers{0};       ///< Writers discovered and QoS-compatible now.
  std::atomic<int> most_matched_writers{0};  ///< The most matched at any time so far.
  std::atomic<std::uint64_t> liveliness_lost{0};  ///< Times a writer stopped being alive.
  /// Of `samples`, those handed over in-process (Reader::Deliver, Handoff).
  std::atomic<std::uint64_t> handed{0};
  /// Samples DDS delivered from a writer whose samples are handed over
  /// in-process (Reader::SkipCopiesOf): dropped, not in `samples`.
  std::atomic<std::uint64_t> copies_skipped{0};
};

/// A DDS writer's or reader's GUID, as its instance handle holds it (a
/// reader's SampleInfo names a sample's writer so).
using Guid = std::array<std::uint8_t, 16>;

/// Keeps a bus's reader callbacks out after Bus::Stop() and lets Stop()
/// wait for those running: shared by the bus's listeners and by the
/// in-process hand-off into its readers (Reader::Deliver), which may
/// outlive the bus.
struct CallbackGate {
  std::atomic<bool> stopped{false};
  std::atomic<int> in_flight{0};  ///< callbacks running now
  /// Counted in flight before `stopped` is read (both sequentially
  /// consistent), so Stop() either keeps the call out or waits for it.
  /// Every Enter() is followed by one Leave(), whatever it returned.
  bool Enter() {
    in_flight.fetch_add(1);
    return !stopped.load();
  }
  void Leave() { in_flight.fetch_sub(1); }
};

class Bus;

template <class Msg>
class Writer {
 public:
  Writer() = default;
  /// Writes one sample; false when DDS refused it (counted in failures()).
  bool Write(const Msg& sample);
  /// Manual liveliness (stance_failover.xml): asserts this writer is alive
  /// without writing. Does nothing when the profile's liveliness is automatic.
  void AssertLiveliness();
  std::uint64_t failures() const { return failures_; }
  /// Its GUID, as the samples it writes carry it (Reader::SkipCopiesOf).
  Guid id() const;
  /// Reader `reader` (Reader::id()) takes this writer's samples in-process
  /// (Handoff): others() leaves it out.
  void HandsTo(const Guid& reader);
  /// Matched readers that do not take its samples in-process (HandsTo):
  /// those of other processes, and any not linked. Lock-free.
  int others() const;
  /// Waits up to `seconds` until every matched reliable reader acknowledged
  /// what was written; false on timeout (a writer about to be destroyed uses
  /// it so its last sample is delivered).
  bool WaitForAcknowledgments(double seconds);
  /// Readers currently matched (discovered, QoS compatible).
  int matched() const;
  /// Of those, the readers that are not watches (a reader made with
  /// `on_owner_lost`, in this participant or another): the downstream
  /// stages' readers.
  int downstream() const;
  explicit operator bool() const { return writer_ != nullptr; }

 private:
  friend class Bus;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::uint64_t failures_ = 0;
};

template <class Msg>
class Reader {
 public:
  /// Called on Fast DDS's thread for each valid sample, with the time it was
  /// taken (CLOCK_MONOTONIC ns). The reference is valid during the call only.
  using Callback = std::function<void(const Msg&, std::int64_t taken_ns)>;
  const ReaderCounters& counters() const { return *counters_; }

  /// The in-process hand-off (handoff.hpp): calls the callback with
  /// `sample`, written in this process, on the caller's thread, as DDS
  /// delivers between participants of one process but without serializing
  /// it (counted in `samples` and `handed`). Nothing after the reader's bus
  /// stopped; its Stop() waits for a call running. Allocation-free.
  void Deliver(const Msg& sample) const;
  /// The samples DDS delivers from writer `writer` are dropped from now on
  /// (counted in `copies_skipped`): that writer hands them over with
  /// Deliver(). Set before the writer's first sample.
  void SkipCopiesOf(const Guid& writer) const;
  /// Its GUID (Writer::HandsTo); zero for a reader without DDS (Bus::MakeLocalReader).
  const Guid& id() const { return shared_->self; }
  /// Reader `other` of this process (Bus::MakeLocalReader) takes every
  /// sample this reader takes from DDS, after this reader's callback, on the
  /// same thread: one DDS reader of a topic per process (Handoff). At most
  /// kMaxFed; throws BusError beyond.
  void Feed(const Reader& other) const;
  static constexpr int kMaxFed = 4;

 private:
  friend class Bus;
  struct Shared;
  struct Fed {
    std::shared_ptr<Shared> shared;
    std::shared_ptr<ReaderCounters> counters;
  };
  struct Shared {
    Guid self{};
    Callback callback;
    std::shared_ptr<CallbackGate> gate;
    std::atomic<bool> skipping{false};
    Guid skip{};  // written before `skipping` is set
    std::array<Fed, kMaxFed> fed;
    std::atomic<int> fed_count{0};  // fed[i] written before it is counted
  };
  /// Deliver() into reader (s, c).
  static void DeliverTo(Shared& s, ReaderCounters& c, const Msg& sample);
  std::shared_ptr<ReaderCounters> counters_ = std::make_shared<ReaderCounters>();
  std::shared_ptr<Shared> shared_ = std::make_shared<Shared>();
};

/// One participant with its publisher and subscriber. Destroying it stops
/// every callback first, then deletes the DDS entities.
class Bus {
 public:
  /// Loads the profiles file and creates the participant. Throws BusError.
  explicit Bus(const BusOptions& options);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  /// A writer on `topic` with the type's writer profile; strength ≥ 0 sets
  /// the ownership strength (EXCLUSIVE ownership comes from the profile).
  template <class Msg>
  Writer<Msg> MakeWriter(const std::string& topic = TopicOf<Msg>::kDefaultTopic,
                         int strength = -1);
  /// A reader on `topic` calling `callback` for every sample and, when
  /// given, `on_owner_lost` each time the reader misses a deadline or a
  /// writer loses its liveliness: with exclusive ownership that is when the
  /// reader releases the topic's owner. `on_owner_lost` runs on Fast DDS's
  /// timer thread, under Fast DDS's locks: it must not call into DDS (a
  /// write from there could deadlock); hand the work to a thread of yours.
  /// A reader with `on_owner_lost` is a watch: its user data says so, and
  /// every writer's downstream() leaves it out.
  template <class Msg>
  Reader<Msg> MakeReader(typename Reader<Msg>::Callback callback,
                         const std::string& topic = TopicOf<Msg>::kDefaultTopic,
                         std::function<void()> on_owner_lost = {});
  /// A reader without a DDS entity: its samples come from this process only
  /// (Reader::Deliver, Reader::Feed), its callback under this bus's Stop().
  template <class Msg>
  Reader<Msg> MakeLocalReader(typename Reader<Msg>::Callback callback);

  /// Stops delivering samples to callbacks (first step of a clean shutdown)
  /// and waits for the callbacks already running to return, so that what
  /// they use may be destroyed afterwards. Not from inside a callback.
  void Stop();
  /// Runs `hook` in Stop(), after the flag and before the wait: for what
  /// delivers samples from a thread of its own (OwnerArbiter), so that it
  /// stops too. Not from inside a callback.
  void OnStop(std::function<void()> hook);
  const BusOptions& options() const { return options_; }
  /// This participant's GUID prefix, hex (as in DiscoveryEvent::participant:
  /// Fast DDS reports a participant's own writers and readers too).
  std::string guid_prefix() const;
  /// This participant's id (its unicast ports: docs/topics.md, "Participant
  /// ids after a crash"); −1 when Fast DDS chose it.
  int participant_id() const;
  /// The profiles file actually loaded.
  const std::string& qos_file() const { return qos_file_; }

 private:
  struct Impl;
  using TypeFactory = eprosima::fastdds::dds::TopicDataType* (*)();
  eprosima::fastdds::dds::DataWriter* CreateWriter(const std::string& topic,
                                                   const std::string& type_name,
                                                   TypeFactory make_type,
                                                   const std::string& profile, int strength);
  using RawCallback = std::function<void(eprosima::fastdds::dds::DataReader*)>;
  /// The new reader's GUID.
  Guid CreateReader(const std::string& topic, const std::string& type_name, TypeFactory make_type,
                    const std::string& profile, RawCallback on_data,
                    std::shared_ptr<ReaderCounters> counters, std::function<void()> on_owner_lost);
  static bool WriteRaw(eprosima::fastdds::dds::DataWriter* writer, const void* sample);
  static void AssertRaw(eprosima::fastdds::dds::DataWriter* writer);
  static int MatchedRaw(eprosima::fastdds::dds::DataWriter* writer);
  static bool WaitAckRaw(eprosima::fastdds::dds::DataWriter* writer, double seconds);
  static int DownstreamRaw(eprosima::fastdds::dds::DataWriter* writer);
  /// Takes the next valid sample into `sample` and its writer's id into
  /// `writer`; false when none is left.
  static bool TakeRaw(eprosima::fastdds::dds::DataReader* reader, void* sample, Guid* writer);
  static Guid IdRaw(const eprosima::fastdds::dds::DataWriter* writer);
  static void HandsToRaw(eprosima::fastdds::dds::DataWriter* writer, const Guid& reader);
  static int OthersRaw(const eprosima::fastdds::dds::DataWriter* writer);
  std::shared_ptr<CallbackGate> gate() const;
  template <class Msg>
  friend class Writer;

  BusOptions options_;
  std::string qos_file_;
  std::unique_ptr<Impl> impl_;
};

// ---- templates ----

template <class Msg>
bool Writer<Msg>::Write(const Msg& sample) {
  if (writer_ == nullptr || !Bus::WriteRaw(writer_, &sample)) {
    ++failures_;
    return false;
  }
  return true;
}

template <class Msg>
Guid Writer<Msg>::id() const {
  return writer_ == nullptr ? Guid{} : Bus::IdRaw(writer_);
}

template <class Msg>
void Writer<Msg>::HandsTo(const Guid& reader) {
  if (writer_ != nullptr) Bus::HandsToRaw(writer_, reader);
}

template <class Msg>
int Writer<Msg>::others() const {
  return writer_ == nullptr ? 0 : Bus::OthersRaw(writer_);
}

template <class Msg>
void Reader<Msg>::DeliverTo(Shared& s, ReaderCounters& c, const Msg& sample) {
  if (!s.gate) return;  // a default-constructed reader: nothing to call
  if (s.gate->Enter()) {
    c.samples.fetch_add(1, std::memory_order_relaxed);
    c.handed.fetch_add(1, std::memory_order_relaxed);
    s.callback(sample, NowNs());
  }
  s.gate->Leave();
}

template <class Msg>
void Reader<Msg>::Deliver(const Msg& sample) const {
  DeliverTo(*shared_, *counters_, sample);
}

template <class Msg>
void Reader<Msg>::Feed(const Reader& other) const {
  const int n = shared_->fed_count.load(std::memory_order_relaxed);
  if (n >= kMaxFed) throw BusError("a reader feeds at most " + std::to_string(kMaxFed) + " others");
  shared_->fed[static_cast<std::size_t>(n)] = {other.shared_, other.counters_};
  shared_->fed_count.store(n + 1, std::memory_order_release);
}

template <class Msg>
void Reader<Msg>::SkipCopiesOf(const Guid& writer) const {
  shared_->skip = writer;
  shared_->skipping.store(true, std::memory_order_release);
}

template <class Msg>
bool Writer<Msg>::WaitForAcknowledgments(double seconds) {
  return writer_ != nullptr && Bus::WaitAckRaw(writer_, seconds);
}

template <class Msg>
int Writer<Msg>::matched() const {
  return writer_ == nullptr ? 0 : Bus::MatchedRaw(writer_);
}

template <class Msg>
int Writer<Msg>::downstream() const {
  return writer_ == nullptr ? 0 : Bus::DownstreamRaw(writer_);
}

template <class Msg>
void Writer<Msg>::AssertLiveliness() {
  if (writer_ != nullptr) Bus::AssertRaw(writer_);
}

template <class Msg>
Writer<Msg> Bus::MakeWriter(const std::string& topic, int strength) {
  using Traits = TopicOf<Msg>;
  Writer<Msg> w;
  w.writer_ = CreateWriter(
      topic, typename Traits::PubSubType().getName(),
      []() -> eprosima::fastdds::dds::TopicDataType* { return new typename Traits::PubSubType(); },
      Traits::kProfile, strength);
  return w;
}

template <class Msg>
Reader<Msg> Bus::MakeReader(typename Reader<Msg>::Callback callback, const std::string& topic,
                            std::function<void()> on_owner_lost) {
  using Traits = TopicOf<Msg>;
  Reader<Msg> r;
  // One preallocated sample per reader: plain types, so taking allocates nothing.
  auto sample = std::make_shared<Msg>();
  auto counters = r.counters_;
  auto shared = r.shared_;
  shared->callback = std::move(callback);
  shared->gate = gate();
  shared->self = CreateReader(
      topic, typename Traits::PubSubType().getName(),
      []() -> eprosima::fastdds::dds::TopicDataType* { return new typename Traits::PubSubType(); },
      Traits::kProfile,
      [sample, counters, shared](eprosima::fastdds::dds::DataReader* reader) {
        Guid from;
        while (TakeRaw(reader, sample.get(), &from)) {
          if (shared->skipping.load(std::memory_order_acquire) && from == shared->skip) {
            counters->copies_skipped.fetch_add(1, std::memory_order_relaxed);
            continue;
          }
          counters->samples.fetch_add(1, std::memory_order_relaxed);
          shared->callback(*sample, NowNs());
          const int fed = shared->fed_count.load(std::memory_order_acquire);
          for (int i = 0; i < fed; ++i) {
            const auto& f = shared->fed[static_cast<std::size_t>(i)];
            Reader<Msg>::DeliverTo(*f.shared, *f.counters, *sample);
          }
        }
      },
      counters, std::move(on_owner_lost));
  return r;
}

template <class Msg>
Reader<Msg> Bus::MakeLocalReader(typename Reader<Msg>::Callback callback) {
  Reader<Msg> r;
  r.shared_->callback = std::move(callback);
  r.shared_->gate = gate();
  return r;
}

}  // namespace stance::bus
