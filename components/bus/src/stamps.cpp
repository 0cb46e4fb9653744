#include "stance/bus/stamps.hpp"

#include <limits>

namespace stance::bus {
namespace {

constexpr std::size_t kSim = static_cast<std::size_t>(Stage::kSimulator);
constexpr std::size_t kEst = static_cast<std::size_t>(Stage::kEstimator);
constexpr std::size_t kP1 = static_cast<std::size_t>(Stage::kPhase1);
constexpr std::size_t kP2 = static_cast<std::size_t>(Stage::kPhase2);
constexpr std::size_t kAct = static_cast<std::size_t>(Stage::kActuation);

/// (later − earlier) [µs], NaN when either stamp is missing.
double Span(std::int64_t earlier, std::int64_t later) {
  if (earlier <= 0 || later <= 0) return std::numeric_limits<double>::quiet_NaN();
  return 1e-3 * static_cast<double>(later - earlier);
}

}  // namespace

const char* MetricName(int metric) {
  static const char* const kNames[kMetricCount] = {
      "state_to_command", "estimator",   "phase1",     "phase2",     "actuation",
      "hop_state",        "hop_problem", "hop_phase1", "hop_phase2", "hop_command"};
  return metric >= 0 && metric < kMetricCount ? kNames[metric] : "unknown";
}

void ChainLatencies(const msg::TickHeader& h, double (&out)[kMetricCount]) {
  const auto& r = h.received_ns();
  const auto& p = h.published_ns();
  out[kStateToCommand] = Span(p[kSim], r[kSim]);
  out[kEstimatorCompute] = Span(r[kEst], p[kEst]);
  out[kPhase1Compute] = Span(r[kP1], p[kP1]);
  out[kPhase2Compute] = Span(r[kP2], p[kP2]);
  out[kActuationCompute] = Span(r[kAct], p[kAct]);
  out[kHopState] = Span(p[kSim], r[kEst]);
  out[kHopProblem] = Span(p[kEst], r[kP1]);
  out[kHopPhase1] = Span(p[kP1], r[kP2]);
  out[kHopPhase2] = Span(p[kP2], r[kAct]);
  out[kHopCommand] = Span(p[kAct], r[kSim]);
}

}  // namespace stance::bus
