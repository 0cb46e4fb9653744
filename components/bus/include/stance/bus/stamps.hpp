// Tick headers: the tick number and per-stage stamps every message carries
// (idl/stance.idl, TickHeader). Stamps are CLOCK_MONOTONIC nanoseconds.
#pragma once

#include <cstdint>
#include <ctime>

#include "stance/bus/tick_gate.hpp"
#include "stance/msg/stance.h"

namespace stance::bus {

/// The stages, as indices into TickHeader's arrays.
enum class Stage : std::uint32_t {
  kSimulator = msg::STAGE_SIMULATOR,
  kEstimator = msg::STAGE_ESTIMATOR,
  kPhase1 = msg::STAGE_PHASE1,
  kPhase2 = msg::STAGE_PHASE2,
  kActuation = msg::STAGE_ACTUATION,
};
const char* ToString(Stage stage);

/// CLOCK_MONOTONIC [ns].
inline std::int64_t NowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

/// Starts a header for tick k (the simulator's): every stamp cleared.
inline void BeginTick(msg::TickHeader& header, std::uint64_t tick, double sim_time) {
  header = msg::TickHeader();
  header.tick(tick);
  header.sim_time(sim_time);
}

/// Marks stage `s` as having taken its input at `received_ns`, as instance `id`.
inline void StampReceived(msg::TickHeader& header, Stage s, std::int64_t received_ns,
                          std::uint32_t id) {
  header.received_ns()[static_cast<std::size_t>(s)] = received_ns;
  header.instance()[static_cast<std::size_t>(s)] = id;
}
/// Marks stage `s` as publishing now; returns the stamp.
inline std::int64_t StampPublished(msg::TickHeader& header, Stage s) {
  const std::int64_t now = NowNs();
  header.published_ns()[static_cast<std::size_t>(s)] = now;
  return now;
}

/// Recognizes a sample of the tick a stage last took from one upstream stage
/// that it must not take again:
/// - a re-send (bus::Republisher) of that sample: the same tick, upstream
///   instance and upstream publish stamp;
/// - that tick from another instance of the upstream stage: a standby's
///   re-send on a release (the primary's sample got here before it died, or
///   it was only late), or the primary's sample after its standby's (a
///   flap). Both instances computed it from the same input.
/// Taking either would compute that tick a second time and send a duplicate
/// on down the chain. The same instance publishing the tick again with a
/// fresh stamp (the simulator's start-up repeat of tick 0) is new. One per
/// input; not thread-safe (the input's lock).
class RepeatFilter {
 public:
  explicit RepeatFilter(Stage upstream) : upstream_(static_cast<std::size_t>(upstream)) {}
  /// True for a sample not to take, as above; otherwise remembers this one
  /// (call it once per sample the stage takes) and returns false.
  bool IsRepeat(const msg::TickHeader& header) {
    const std::uint32_t instance = header.instance()[upstream_];
    const std::int64_t published = header.published_ns()[upstream_];
    if (have_ && header.tick() == tick_ && (instance != instance_ || published == published_)) {
      return true;
    }
    switched_from_ = have_ && instance != instance_ ? instance_ : 0;
    have_ = true;
    tick_ = header.tick();
    instance_ = instance;
    published_ = published;
    return false;
  }
  /// After IsRepeat() returned false: the instance of the upstream stage the
  /// sample taken before this one came from, when this one came from another
  /// (a failover, a hot swap or a flap); 0 otherwise.
  std::uint32_t switched_from() const { return switched_from_; }
  Stage upstream() const { return static_cast<Stage>(upstream_); }

 private:
  std::size_t upstream_;
  std::uint32_t switched_from_ = 0;
  bool have_ = false;
  std::uint64_t tick_ = 0;
  std::uint32_t instance_ = 0;
  std::int64_t published_ = 0;
};

/// The latencies of one tick through the chain, from the stamps of the
/// JointCommand that ends it (the order of stance-sim's telemetry columns and
/// summary, and of stance-spy's latency table).
enum Metric : int {
  kStateToCommand = 0,  ///< sim published state k → sim received command k (the round trip)
  kEstimatorCompute,    ///< each stage: published − received
  kPhase1Compute,
  kPhase2Compute,
  kActuationCompute,
  kHopState,    ///< sim published → estimator received
  kHopProblem,  ///< estimator published → phase1 received
  kHopPhase1,   ///< phase1 published → phase2 received
  kHopPhase2,   ///< phase2 published → actuation received
  kHopCommand,  ///< actuation published → sim received
  kMetricCount
};
/// "state_to_command", "estimator", ..., "hop_command".
const char* MetricName(int metric);
/// Every metric of `header` [µs]; NaN where a stamp is missing (a stage the
/// tick did not pass, e.g. Phase II in a fallback command).
void ChainLatencies(const msg::TickHeader& header, double (&out_us)[kMetricCount]);

}  // namespace stance::bus
