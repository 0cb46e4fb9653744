// Bus: one Fast DDS participant per node, QoS from XML profiles.
#include "stance/bus/bus.hpp"
#include "stance/bus/node.hpp"
#include "stance/bus/security.hpp"
#include "stance/core/data_files.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <set>
#include <thread>
#include <sys/stat.h>
#include <vector>

namespace stance::bus {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

const char* ToString(Stage stage) {
  switch (stage) {
    case Stage::kSimulator:
      return "simulator";
    case Stage::kEstimator:
      return "estimator";
    case Stage::kPhase1:
      return "phase1";
    case Stage::kPhase2:
      return "phase2";
    case Stage::kActuation:
      return "actuation";
  }
  return "unknown";
}

namespace {

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string ResolveQosFile(const std::string& requested) {
  if (!requested.empty()) return requested;
  if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env && *env) return env;
  return DataFile("qos/stance_profiles.xml");
}

/// Profiles are process-wide in Fast DDS, and a name defined again by a
/// second file is ignored (the first definition wins): a process uses one
/// profiles file, loaded once; another one is refused instead of being
/// silently half-applied.
void LoadProfiles(const std::string& file) {
  static std::mutex mutex;
  static std::string loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded == file) return;
  if (!loaded.empty()) {
    throw BusError(file + ": this process already uses the QoS profiles of " + loaded +
                   "; Fast DDS keeps profiles process-wide (the first definition of a name "
                   "wins), so a process uses one profiles file");
  }
  if (!FileExists(file)) throw BusError("QoS profiles file not found: " + file);
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) !=
      ReturnCode_t::RETCODE_OK) {
    throw BusError(file + ": Fast DDS could not parse this XML profiles file");
  }
  loaded = file;
}

class Listener : public dds::DataReaderListener {
 public:
  Listener(std::function<void(dds::DataReader*)> on_data, std::shared_ptr<ReaderCounters> counters,
           std::function<void()> on_owner_lost, CallbackGate* gate)
      : on_data_(std::move(on_data)),
        counters_(std::move(counters)),
        on_owner_lost_(std::move(on_owner_lost)),
        gate_(gate) {}

  void on_data_available(dds::DataReader* reader) override {
    if (gate_->Enter()) on_data_(reader);
    gate_->Leave();
  }
  void on_requested_deadline_missed(dds::DataReader*,
                                    const dds::RequestedDeadlineMissedStatus&) override {
    counters_->deadline_missed.fetch_add(1, std::memory_order_relaxed);
    OwnerLost();
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
    counters_->alive_writers.store(s.alive_count, std::memory_order_relaxed);
    if (s.not_alive_count_change > 0) {
      counters_->liveliness_lost.fetch_add(static_cast<std::uint64_t>(s.not_alive_count_change),
                                           std::memory_order_relaxed);
      OwnerLost();
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    counters_->matched_writers.store(s.current_count, std::memory_order_relaxed);
    if (s.current_count > counters_->most_matched_writers.load(std::memory_order_relaxed)) {
      counters_->most_matched_writers.store(s.current_count, std::memory_order_relaxed);
    }
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override {
    counters_->lost.store(static_cast<std::uint64_t>(s.total_count), std::memory_order_relaxed);
  }

 private:
  void OwnerLost() {
    if (!on_owner_lost_) return;
    if (gate_->Enter()) on_owner_lost_();
    gate_->Leave();
  }

  std::function<void(dds::DataReader*)> on_data_;
  std::shared_ptr<ReaderCounters> counters_;
  std::function<void()> on_owner_lost_;
  CallbackGate* gate_;  // the bus's, which outlives its listeners
};

std::string GuidPrefix(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < eprosima::fastrtps::rtps::GuidPrefix_t::size; ++i) {
    out += kHex[prefix.value[i] >> 4];
    out += kHex[prefix.value[i] & 0xf];
  }
  return out;
}

using eprosima::fastrtps::rtps::GUID_t;

/// The user data that marks a reader as a watch (a standby's reader of its
/// own output topic, Republisher::WatchOwner), for writers to leave out of
/// their downstream count.
const std::vector<eprosima::fastrtps::rtps::octet> kWatchMark{'s', 't', 'a', 'n', 'c', 'e', '/',
                                                              'w', 'a', 't', 'c', 'h'};

/// The watch readers this participant knows: its own, and those discovery
/// reported with the mark. Written on Fast DDS's threads, read on any.
struct WatchRegistry {
  std::mutex mutex;
  std::set<GUID_t> watches;
  void Set(const GUID_t& guid, bool is_watch) {
    std::lock_guard<std::mutex> lock(mutex);
    if (is_watch) {
      watches.insert(guid);
    } else {
      watches.erase(guid);
    }
  }
};

/// Keeps the readers a writer is matched with (by GUID, from its
/// publication-matched callbacks), so that downstream() can leave the
/// watches out: DataWriter::get_matched_subscriptions() is not implemented in
/// Fast DDS 2.9.
class WriterListener : public dds::DataWriterListener {
 public:
  explicit WriterListener(WatchRegistry* registry) : registry_(registry) {}
  // Fast DDS hands the listener the status it reads, and reading the status
  // resets current_count_change: a get_publication_matched_status() on
  // another thread between the match and this call leaves the change 0 here
  // (a TSan run missed a reader so for 10 s). So Bus::MatchedRaw() reads
  // this listener's count instead, and a change of 0 is told by the count.
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    GUID_t reader;
    eprosima::fastrtps::rtps::iHandle2GUID(reader, s.last_subscription_handle);
    std::lock_guard<std::mutex> lock(mutex_);
    const auto known = static_cast<std::int32_t>(matched_.size());
    if (s.current_count_change > 0 || (s.current_count_change == 0 && s.current_count > known)) {
      matched_.insert(reader);
    } else if (s.current_count_change < 0 ||
               (s.current_count_change == 0 && s.current_count < known)) {
      matched_.erase(reader);
    }
    CountOthers();
  }
  /// `reader` takes the writer's samples in-process (Writer::HandsTo).
  void HandsTo(const GUID_t& reader) {
    std::lock_guard<std::mutex> lock(mutex_);
    handed_.insert(reader);
    CountOthers();
  }
  /// Matched readers not handed to in-process.
  int Others() const { return others_.load(std::memory_order_acquire); }
  /// Matched readers, watches included.
  int Matched() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(matched_.size());
  }
  /// Matched readers that are not watches.
  int Downstream() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::lock_guard<std::mutex> watches(registry_->mutex);
    int count = 0;
    for (const GUID_t& reader : matched_) count += registry_->watches.count(reader) == 0 ? 1 : 0;
    return count;
  }

 private:
  void CountOthers() {  // under mutex_
    int n = 0;
    for (const GUID_t& reader : matched_) n += handed_.count(reader) == 0 ? 1 : 0;
    others_.store(n, std::memory_order_release);
  }

  WatchRegistry* registry_;
  mutable std::mutex mutex_;
  std::set<GUID_t> matched_;
  std::set<GUID_t> handed_;
  std::atomic<int> others_{0};
};

/// A DDS instance handle (a writer's or reader's GUID) as a Guid.
Guid ToGuid(const dds::InstanceHandle_t& handle) {
  Guid id;
  std::memcpy(id.data(), handle.value, id.size());
  return id;
}

/// The bus's listener of `writer` (CreateWriter gives every writer one);
/// Fast DDS hands it back as const.
WriterListener* ListenerOf(const dds::DataWriter* writer) {
  return const_cast<WriterListener*>(dynamic_cast<const WriterListener*>(writer->get_listener()));
}

/// Records the watch readers discovery reports and turns Fast DDS's
/// discovery callbacks into DiscoveryEvents (when there is a callback).
class DiscoveryListener : public dds::DomainParticipantListener {
 public:
  DiscoveryListener(std::function<void(const DiscoveryEvent&)> callback, WatchRegistry* registry,
                    bool log_authentication)
      : callback_(std::move(callback)),
        registry_(registry),
        log_authentication_(log_authentication) {}
  void on_participant_discovery(dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    if (log_authentication_ && info.status == Info::DISCOVERED_PARTICIPANT) {
      std::lock_guard<std::mutex> lock(names_mutex_);
      names_[GuidPrefix(info.info.m_guid.guidPrefix)] = info.info.m_participantName.to_string();
    }
    if (info.status == Info::CHANGED_QOS_PARTICIPANT || !callback_) return;
    DiscoveryEvent e;
    e.kind = DiscoveryEvent::Kind::kParticipant;
    e.alive = info.status == Info::DISCOVERED_PARTICIPANT;
    e.participant = GuidPrefix(info.info.m_guid.guidPrefix);
    e.name = info.info.m_participantName.to_string();
    callback_(e);
  }
  void on_publisher_discovery(dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    if (info.status == Info::CHANGED_QOS_WRITER || !callback_) return;
    Endpoint(DiscoveryEvent::Kind::kWriter, info.status == Info::DISCOVERED_WRITER, info.info);
  }
  void on_subscriber_discovery(dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    if (info.status == Info::CHANGED_QOS_READER) return;
    if (info.info.m_qos.m_userData.data_vec() == kWatchMark) {
      registry_->Set(info.info.guid(), info.status == Info::DISCOVERED_READER);
    }
    if (!callback_) return;
    Endpoint(DiscoveryEvent::Kind::kReader, info.status == Info::DISCOVERED_READER, info.info);
  }

 private:
  /// A writer's or reader's discovery data (WriterProxyData / ReaderProxyData).
  template <class ProxyData>
  void Endpoint(DiscoveryEvent::Kind kind, bool alive, const ProxyData& data) {
    DiscoveryEvent e;
    e.kind = kind;
    e.alive = alive;
    e.participant = GuidPrefix(data.guid().guidPrefix);
    e.topic = data.topicName().to_string();
    e.type = data.typeName().to_string();
    callback_(e);
  }

#if HAVE_SECURITY
  /// One line per remote participant authenticated, or refused: which pairs
  /// of a secured set trust each other (docs/security.md).
  void onParticipantAuthentication(
      dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (!log_authentication_) return;
    using Info = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    const std::string guid = GuidPrefix(info.guid.guidPrefix);
    std::string name = "?";
    {
      std::lock_guard<std::mutex> lock(names_mutex_);
      if (auto it = names_.find(guid); it != names_.end() && !it->second.empty()) name = it->second;
    }
    if (info.status == Info::AUTHORIZED_PARTICIPANT) {
      Log(LogLevel::kInfo, "DDS Security: %s (%s) authenticated and authorized", name.c_str(),
          guid.c_str());
    } else {
      Log(LogLevel::kWarn,
          "DDS Security: %s (%s) refused: not authenticated, or its permissions not valid here",
          name.c_str(), guid.c_str());
    }
  }
#endif

  std::function<void(const DiscoveryEvent&)> callback_;
  WatchRegistry* registry_;
  bool log_authentication_;
  std::mutex names_mutex_;
  std::map<std::string, std::string> names_;  // guid prefix -> participant name
};

}  // namespace

struct Bus::Impl {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::map<std::string, dds::Topic*> topics;
  std::vector<std::unique_ptr<Listener>> listeners;
  // Reader callbacks: Fast DDS's threads and the in-process hand-off's.
  std::shared_ptr<CallbackGate> gate = std::make_shared<CallbackGate>();
  std::mutex stop_mutex;
  std::vector<std::function<void()>> stop_hooks;  // Bus::OnStop
  WatchRegistry watches;
  std::unique_ptr<DiscoveryListener> discovery;
  std::vector<std::unique_ptr<WriterListener>> writer_listeners;
  std::unique_ptr<SecurityFiles> security;  // null: no DDS Security

  /// Why a writer or reader on `topic` was not created, when security is on.
  std::string Refused(const std::string& topic, bool publish) const {
    if (!security) return "";
    const auto& granted = publish ? security->publish : security->subscribe;
    const char* verb = publish ? "publish on" : "subscribe to";
    if (!Grants(granted, topic)) {
      return ": refused by access control: identity '" + security->identity + "' may not " + verb +
             " " + topic + " (" + security->permissions + " does not grant it; `deploy/stance-security " +
             "list` shows what each identity may do)";
    }
    return ": refused by DDS Security although " + security->permissions + " grants " + verb +
           " it; see Fast DDS's log lines above (the governance " + security->governance +
           " has no rule for it?)";
  }

  dds::Topic* GetTopic(const std::string& name, const std::string& type_name,
                       TypeFactory make_type) {
    if (auto it = topics.find(name); it != topics.end()) return it->second;
    if (participant->find_type(type_name).empty()) {
      dds::TypeSupport type(make_type());
      // Other vendors (Cyclone DDS) match our @final types without type
      // information; filling it in makes them refuse the match.
      type->auto_fill_type_information(false);
      type->auto_fill_type_object(false);
      if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
        throw BusError("could not register type " + type_name);
      }
    }
    dds::Topic* topic = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw BusError("could not create topic " + name);
    topics.emplace(name, topic);
    return topic;
  }
};

namespace {
// Fast DDS's own log (security errors, warnings) on stderr, all of it: its
// default consumer writes to stdout, which is the programs' data (stance-spy's
// JSON lines; a "[SECURITY Error] ..." line among them broke a reader of
// them, integration.security_capture, 2026-12-24). The nodes' logs take both.
// Warnings too, not only errors (Fast DDS's default): a shared-memory port
// found broken or reset ("SHM Listener on port N failure", "Zombie. Reset the
// port", "Buffer is being invalidated"), a receive error, are warnings in
// 2.9.1, and each is a reader silently deaf to a peer unless it is shown
// (the unexplained kill_phase2 / sim_restart failures, docs/benchmarks.md).
//
// Plain text: Fast DDS's own consumers colour every line with ANSI escapes,
// which the stages' log files and a grep of them do not want.
class PlainStderrConsumer : public dds::LogConsumer {
 public:
  void Consume(const dds::Log::Entry& entry) override {
    print_timestamp(std::cerr, entry, false);
    print_header(std::cerr, entry, false);
    print_message(std::cerr, entry, false);
    print_context(std::cerr, entry, false);
    print_new_line(std::cerr, false);
  }
};

void FastDdsLogToStderr() {
  static std::once_flag once;
  std::call_once(once, [] {
    dds::Log::ClearConsumers();
    dds::Log::RegisterConsumer(std::make_unique<PlainStderrConsumer>());
    dds::Log::SetVerbosity(dds::Log::Kind::Warning);
    // But not the one warning that comes at the tick's rate: DDS Security's
    // "No key material yet" for each sample to or from a participant whose
    // handshake has not finished (17 000 lines in 30 s of a pair that never
    // authenticated, docs/security.md); the stages log that pair themselves.
    dds::Log::SetErrorStringFilter(std::regex("^(?!No key material yet)"));
  });
}

// Whether a participant of these QoS has a shared-memory transport: only
// those leave port files in /dev/shm (UnusedParticipantId would give every
// other one id 0).
bool UsesSharedMemory(const dds::DomainParticipantQos& qos) {
  if (qos.transport().use_builtin_transports) return true;  // UDPv4 + SHM
  for (const auto& t : qos.transport().user_transports) {
    if (dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get())) {
      return true;
    }
  }
  return false;
}

// The participant id (which fixes the participant's unicast ports) of a new
// participant on `domain`: the lowest that this process has not given before,
// on any domain (Fast DDS refuses a second participant of an id in a process,
// whatever its domain), and whose shared-memory port files are not in
// /dev/shm; -1 (Fast DDS's own choice) when none up to 119 (62 on domain
// 232) is left.
//
// Why not Fast DDS's choice: it takes the lowest port that it can open, which
// after a SIGKILL is the dead participant's. Fast DDS 2.9.1 then finds that
// port a zombie and recreates it, while a live writer that sent to the dead
// participant may keep its mapping of the old, unlinked port and push into a
// ring nobody reads (fixed upstream by eProsima/Fast-DDS#3642, in 2.9.2;
// Debian 12 has 2.9.1). A simulator restarted after a SIGKILL was then deaf
// to the controller (integration.sim_restart, 2026-12-24; docs/topics.md,
// "Participant ids after a crash"). Ports: Fast DDS's defaults, 7400 + 250 ·
// domain + 10 (discovery) or 11 (user data) + 2 · id; files
// /dev/shm/fastrtps_port<N>. A live participant's files are there too, so its
// id is skipped as Fast DDS would skip it; a participant that ends cleanly
// removes its files, a killed one leaves them until deploy/clean-shm.sh.
int UnusedParticipantId(int domain) {
  // The user-data port must stay a port: id ≤ 62 on domain 232.
  const int max_id = std::min(119, (65535 - 7400 - 250 * domain - 11) / 2);
  static std::mutex mutex;
  static std::set<int> given;  // by this process, on any domain: Fast DDS's ids are per process
  std::lock_guard<std::mutex> lock(mutex);
  for (int id = 0; id <= max_id; ++id) {
    if (given.count(id) != 0) continue;
    const int meta = 7400 + 250 * domain + 10 + 2 * id;
    bool used = false;
    for (int port : {meta, meta + 1}) {
      struct stat st {};
      const std::string file = "/dev/shm/fastrtps_port" + std::to_string(port);
      if (::stat(file.c_str(), &st) == 0) used = true;
    }
    if (!used) {
      given.insert(id);
      return id;
    }
  }
  return -1;
}
}  // namespace

Bus::Bus(const BusOptions& options)
    : options_(options), qos_file_(ResolveQosFile(options.qos_file)), impl_(new Impl) {
  FastDdsLogToStderr();
  LoadProfiles(qos_file_);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos pqos;
  if (factory->get_participant_qos_from_profile(options.transport, pqos) !=
      ReturnCode_t::RETCODE_OK) {
    throw BusInputError("--transport " + options.transport + ": " + qos_file_ +
                        " has no participant profile named '" + options.transport +
                        "' (stance's profiles files have shm and udp)");
  }
  pqos.name(options.name);
  if (options.domain < 0 || options.domain > 232) {
    throw BusError("DDS domain " + std::to_string(options.domain) + " is outside 0..232");
  }
  bool chose_id = false;
  if (pqos.wire_protocol().participant_id < 0 && UsesSharedMemory(pqos)) {
    pqos.wire_protocol().participant_id = UnusedParticipantId(options.domain);
    chose_id = pqos.wire_protocol().participant_id >= 0;
  }
  if (!options.security_dir.empty()) {
    // Checked here, so a bad file is named; Fast DDS would only fail to create the participant.
    impl_->security =
        std::make_unique<SecurityFiles>(LoadSecurityFiles(options.security_dir, options.identity));
    for (const auto& [name, value] : SecurityProperties(*impl_->security)) {
      pqos.properties().properties().emplace_back(name, value);
    }
  }
  // Discovery callbacks come whatever the status mask; none of the
  // participant's other statuses are wanted here. Always listened to: the
  // watch readers of other participants are known from their discovery.
  impl_->discovery = std::make_unique<DiscoveryListener>(options.on_discovery, &impl_->watches,
                                                         impl_->security != nullptr);
  const dds::StatusMask mask = dds::StatusMask::none();
  impl_->participant = factory->create_participant(static_cast<dds::DomainId_t>(options.domain),
                                                   pqos, impl_->discovery.get(), mask);
  if (impl_->participant == nullptr && chose_id) {
    // The id is another participant's of this process that Fast DDS numbered
    // itself (one without shared memory): Fast DDS's own choice then.
    pqos.wire_protocol().participant_id = -1;
    impl_->participant = factory->create_participant(static_cast<dds::DomainId_t>(options.domain),
                                                     pqos, impl_->discovery.get(), mask);
  }
  if (impl_->participant == nullptr && impl_->security) {
    const SecurityFiles& f = *impl_->security;
    throw BusError("could not create a secure DDS participant on domain " +
                   std::to_string(options.domain) + " as identity '" + f.identity +
                   "': Fast DDS's security plugins refused the files (its log lines above say "
                   "why): " + f.identity_ca + ", " + f.certificate + ", " + f.private_key + ", " +
                   f.permissions_ca + ", " + f.governance + ", " + f.permissions);
  }
  if (impl_->participant == nullptr) {
    throw BusError("could not create a DDS participant on domain " +
                   std::to_string(options.domain) + " with profile '" + options.transport + "'");
  }
  impl_->publisher = impl_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    throw BusError("could not create the DDS publisher/subscriber");
  }
}

Bus::~Bus() {
  Stop();
  if (impl_->participant != nullptr) {
    impl_->participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
  }
}

std::string Bus::guid_prefix() const {
  return impl_->participant ? GuidPrefix(impl_->participant->guid().guidPrefix) : "";
}

int Bus::participant_id() const {
  return impl_->participant ? impl_->participant->get_qos().wire_protocol().participant_id : -1;
}

void Bus::OnStop(std::function<void()> hook) {
  std::lock_guard<std::mutex> lock(impl_->stop_mutex);
  impl_->stop_hooks.push_back(std::move(hook));
}

void Bus::Stop() {
  impl_->gate->stopped.store(true);
  {
    std::lock_guard<std::mutex> lock(impl_->stop_mutex);
    for (auto& hook : impl_->stop_hooks) hook();
    impl_->stop_hooks.clear();
  }
  // A callback that started before the flag finishes before Stop() returns,
  // so the caller may then destroy what its callbacks use.
  while (impl_->gate->in_flight.load() != 0) std::this_thread::yield();
}

dds::DataWriter* Bus::CreateWriter(const std::string& topic_name, const std::string& type_name,
                                   TypeFactory make_type, const std::string& profile,
                                   int strength) {
  dds::Topic* topic = impl_->GetTopic(topic_name, type_name, make_type);
  dds::DataWriterQos qos;
  const std::string name = profile + "_writer";
  if (impl_->publisher->get_datawriter_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK) {
    throw BusError(qos_file_ + ": no data_writer profile named '" + name + "'");
  }
  if (strength >= 0) qos.ownership_strength().value = static_cast<std::uint32_t>(strength);
  impl_->writer_listeners.push_back(std::make_unique<WriterListener>(&impl_->watches));
  dds::DataWriter* writer = impl_->publisher->create_datawriter(
      topic, qos, impl_->writer_listeners.back().get(), dds::StatusMask::publication_matched());
  if (writer == nullptr) {
    throw BusError("could not create a writer on " + topic_name + impl_->Refused(topic_name, true));
  }
  return writer;
}

Guid Bus::CreateReader(const std::string& topic_name, const std::string& type_name,
                       TypeFactory make_type, const std::string& profile, RawCallback on_data,
                       std::shared_ptr<ReaderCounters> counters,
                       std::function<void()> on_owner_lost) {
  dds::Topic* topic = impl_->GetTopic(topic_name, type_name, make_type);
  dds::DataReaderQos qos;
  const std::string name = profile + "_reader";
  if (impl_->subscriber->get_datareader_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK) {
    throw BusError(qos_file_ + ": no data_reader profile named '" + name + "'");
  }
  const bool watch = static_cast<bool>(on_owner_lost);
  if (watch) qos.user_data().data_vec(kWatchMark);
  impl_->listeners.push_back(
      std::make_unique<Listener>(std::move(on_data), std::move(counters), std::move(on_owner_lost),
                                 impl_->gate.get()));
  dds::DataReader* reader =
      impl_->subscriber->create_datareader(topic, qos, impl_->listeners.back().get());
  if (reader == nullptr) {
    throw BusError("could not create a reader on " + topic_name + impl_->Refused(topic_name, false));
  }
  // Discovery does not report a participant's own readers.
  if (watch) impl_->watches.Set(reader->guid(), true);
  return ToGuid(dds::InstanceHandle_t(reader->guid()));
}

bool Bus::WriteRaw(dds::DataWriter* writer, const void* sample) {
  return writer->write(const_cast<void*>(sample));
}

void Bus::AssertRaw(dds::DataWriter* writer) {
  // Only manual liveliness can be asserted: with AUTOMATIC (the default
  // profiles) Fast DDS would log an error, and allocate, on every call.
  if (writer->get_qos().liveliness().kind != dds::AUTOMATIC_LIVELINESS_QOS) {
    writer->assert_liveliness();
  }
}

int Bus::MatchedRaw(dds::DataWriter* writer) {
  // Not get_publication_matched_status(): it would race with the listener
  // (WriterListener, above). Every writer the bus makes has one.
  if (const WriterListener* listener = ListenerOf(writer)) return listener->Matched();
  dds::PublicationMatchedStatus status;
  writer->get_publication_matched_status(status);
  return status.current_count;
}

bool Bus::WaitAckRaw(dds::DataWriter* writer, double seconds) {
  const auto sec = static_cast<std::int32_t>(seconds);
  const auto nsec = static_cast<std::uint32_t>((seconds - static_cast<double>(sec)) * 1e9);
  return writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(sec, nsec)) ==
         ReturnCode_t::RETCODE_OK;
}

int Bus::DownstreamRaw(dds::DataWriter* writer) {
  const WriterListener* listener = ListenerOf(writer);
  return listener != nullptr ? listener->Downstream() : MatchedRaw(writer);
}

bool Bus::TakeRaw(dds::DataReader* reader, void* sample, Guid* writer) {
  dds::SampleInfo info;
  while (reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) {
      *writer = ToGuid(info.publication_handle);
      return true;
    }
  }
  return false;
}

Guid Bus::IdRaw(const dds::DataWriter* writer) { return ToGuid(writer->get_instance_handle()); }

void Bus::HandsToRaw(dds::DataWriter* writer, const Guid& reader) {
  dds::InstanceHandle_t handle;
  std::memcpy(handle.value, reader.data(), reader.size());
  GUID_t guid;
  eprosima::fastrtps::rtps::iHandle2GUID(guid, handle);
  if (WriterListener* listener = ListenerOf(writer)) listener->HandsTo(guid);
}

int Bus::OthersRaw(const dds::DataWriter* writer) {
  const WriterListener* listener = ListenerOf(writer);
  return listener != nullptr ? listener->Others() : MatchedRaw(const_cast<dds::DataWriter*>(writer));
}

std::shared_ptr<CallbackGate> Bus::gate() const { return impl_->gate; }

}  // namespace stance::bus
