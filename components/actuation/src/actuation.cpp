#include "stance/actuation/actuation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stance::actuation {

const char* ToString(Mode mode) {
  switch (mode) {
    case Mode::kNormal:
      return "normal";
    case Mode::kFallback:
      return "fallback";
    case Mode::kSafe:
      return "safe";
  }
  return "unknown";
}

const char* ToString(Reason reason) {
  switch (reason) {
    case Reason::kNone:
      return "none";
    case Reason::kPhase2Late:
      return "phase2_late";
    case Reason::kPhase2Failed:
      return "phase2_failed";
    case Reason::kInputsStale:
      return "inputs_stale";
    case Reason::kPhase1Failed:
      return "phase1_failed";
    case Reason::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

Actuation::Actuation(ActuationParameters params) : params_(std::move(params)) {
  if (params_.effort_limit.size() != params_.posture.size()) {
    throw std::invalid_argument("actuation: effort_limit and posture sizes differ");
  }
  for (Index j = 0; j < params_.effort_limit.size(); ++j) {
    if (!(params_.effort_limit[j] > 0.0)) {
      throw std::invalid_argument("actuation: effort limit of joint " + std::to_string(j) +
                                  " is not > 0");
    }
  }
  if (!std::isfinite(params_.safe_kp) || !std::isfinite(params_.safe_kd) || params_.safe_kp < 0 ||
      params_.safe_kd < 0) {
    throw std::invalid_argument("actuation: safe-mode gains must be finite and >= 0");
  }
}

bool Actuation::Usable(const SolutionInput& s) const {
  if (!s.present || s.x == nullptr) return false;
  for (Index j = 0; j < nq(); ++j) {
    if (!std::isfinite(s.x[j])) return false;
  }
  return true;
}

void Actuation::Decide(const TickInputs& in, Command& out) const {
  const Index n = nq();
  if (out.tau.size() != n) out.tau.resize(n);
  using contact::PhaseStatus;
  const bool p2_solved = in.phase2.present && in.phase2.status == PhaseStatus::kSolved;
  const bool p2_fallback = in.phase2.present && in.phase2.status == PhaseStatus::kFallback;
  const bool p1_solved = in.phase1.present && in.phase1.status == PhaseStatus::kSolved;
  const double* source = nullptr;
  if ((p2_solved || p2_fallback) && Usable(in.phase2)) {
    source = in.phase2.x;
    out.mode = p2_solved ? Mode::kNormal : Mode::kFallback;
    out.reason = p2_solved ? Reason::kNone : Reason::kPhase2Failed;
  } else if (p1_solved && Usable(in.phase1)) {
    source = in.phase1.x;
    out.mode = Mode::kFallback;
    if (!in.phase2.present) {
      out.reason = Reason::kPhase2Late;
    } else if (p2_solved || p2_fallback) {
      out.reason = Reason::kNonFinite;  // Phase II claimed success with unusable torques.
    } else {
      out.reason = Reason::kPhase2Failed;
    }
  } else {
    out.mode = Mode::kSafe;
    if (p1_solved) {
      out.reason = Reason::kNonFinite;
    } else if (in.phase1.present) {
      out.reason = Reason::kPhase1Failed;
    } else {
      out.reason = Reason::kInputsStale;
    }
  }
  bool state_ok = in.q != nullptr && in.qd != nullptr;
  for (Index j = 0; state_ok && j < n; ++j) {
    state_ok = std::isfinite(in.q[j]) && std::isfinite(in.qd[j]);
  }
  bool hold_ok = params_.safe_feedforward && in.hold_tau != nullptr;
  for (Index j = 0; hold_ok && j < n; ++j) hold_ok = std::isfinite(in.hold_tau[j]);
  out.saturated = 0;
  for (Index j = 0; j < n; ++j) {
    double t = 0.0;
    if (source != nullptr) {
      t = source[j];
    } else if (state_ok) {
      t = params_.safe_kp * (params_.posture[j] - in.q[j]) - params_.safe_kd * in.qd[j];
      if (hold_ok) t += in.hold_tau[j];
    }
    const double limit = params_.effort_limit[j];
    if (std::abs(t) > limit) {
      ++out.saturated;
      t = std::clamp(t, -limit, limit);
    }
    out.tau[j] = t;
  }
}

}  // namespace stance::actuation
