// StandMonitor: landing, evaluation window, height error, tilt, slip, verdict.
#include "stance/sim/stand_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace stance::sim {
namespace {
constexpr double kRadToDeg = 57.29577951308232;
}  // namespace

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kStood:
      return "stood";
    case Verdict::kOutOfBounds:
      return "out_of_bounds";
    case Verdict::kFell:
      return "fell";
    case Verdict::kDiverged:
      return "diverged";
  }
  return "unknown";
}

double TiltDeg(const Eigen::Quaterniond& q) {
  const double c = std::clamp(q.toRotationMatrix()(2, 2), -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

StandMonitor::StandMonitor(const config::Criteria& criteria, double nominal_height, Index num_feet)
    : criteria_(criteria),
      nominal_height_(nominal_height),
      anchors_(static_cast<std::size_t>(num_feet) * kAnchorsPerWindow, Vector3::Zero()),
      anchor_count_(static_cast<std::size_t>(num_feet), 0),
      anchor_next_(static_cast<std::size_t>(num_feet), 0),
      anchor_due_(static_cast<std::size_t>(num_feet), 0.0),
      p0_(static_cast<std::size_t>(num_feet), Vector3::Zero()),
      slide0_(static_cast<std::size_t>(num_feet), 0.0),
      was_touching_(static_cast<std::size_t>(num_feet), false) {}

void StandMonitor::ResetAnchors(std::size_t f, double t, const Vector3& p) {
  anchors_[f * kAnchorsPerWindow] = p;
  anchor_count_[f] = 1;
  anchor_next_[f] = 1 % kAnchorsPerWindow;
  anchor_due_[f] = t + criteria_.slip_window / kAnchorsPerWindow;
}

double StandMonitor::SlipOverWindow(std::size_t f, double t, const Vector3& p) {
  Vector3* ring = &anchors_[f * kAnchorsPerWindow];
  // Due anchors are kept on the schedule set by the stance's first one, so
  // the oldest kept is never more than one window (plus a tick) old.
  if (criteria_.slip_window > 0.0 && t >= anchor_due_[f] - 1e-12) {
    ring[anchor_next_[f]] = p;
    anchor_next_[f] = (anchor_next_[f] + 1) % kAnchorsPerWindow;
    anchor_count_[f] = std::min(anchor_count_[f] + 1, kAnchorsPerWindow);
    anchor_due_[f] += criteria_.slip_window / kAnchorsPerWindow;
  }
  // From the oldest anchor kept: the stance's first while the stance is
  // younger than a window (so a short run is judged as before), else the one
  // 0.9 to 1.0 windows old. Not the largest distance to any anchor kept:
  // that would judge a short run by its peak-to-peak motion instead of its
  // distance from touchdown, stricter than before for the same run.
  const int oldest = anchor_count_[f] < kAnchorsPerWindow ? 0 : anchor_next_[f];
  return (p - ring[oldest]).head<2>().norm();
}

bool StandMonitor::Update(const RobotState& now,
                          const std::vector<sim::FootContact>& truth) {
  const std::size_t feet = std::min(p0_.size(), truth.size());
  touching_ = 0;
  for (std::size_t f = 0; f < feet; ++f) touching_ += truth[f].touching ? 1 : 0;
  if (t_touch_ < 0.0 && touching_ == static_cast<int>(p0_.size())) t_touch_ = now.time;
  height_error_ = std::abs(now.p_WB.z() - nominal_height_);
  tilt_deg_ = TiltDeg(now.q_WB);
  if (height_error_ > criteria_.fall_height || tilt_deg_ > criteria_.fall_tilt_deg) {
    if (!fell_) {
      fell_ = true;
      reason_ = "fell at t = " + std::to_string(now.time) + " s (height error " +
                std::to_string(height_error_) + " m, tilt " + std::to_string(tilt_deg_) +
                " deg)";
    }
    return false;
  }
  if (!window_ && t_touch_ >= 0.0 && now.time >= t_touch_ + criteria_.settle - 1e-12) {
    window_ = true;
    window_start_ = now.time;
    for (std::size_t f = 0; f < feet; ++f) {
      p0_[f] = truth[f].p_WP;
      slide0_[f] = truth[f].slide;
      ResetAnchors(f, now.time, truth[f].p_WP);
    }
  }
  if (window_) {
    max_height_error_ = std::max(max_height_error_, height_error_);
    max_tilt_deg_ = std::max(max_tilt_deg_, tilt_deg_);
    for (std::size_t f = 0; f < feet; ++f) {
      if (!truth[f].touching) continue;
      if (!was_touching_[f]) {  // a new stance: slip is measured from its touchdown
        p0_[f] = truth[f].p_WP;
        slide0_[f] = truth[f].slide;
        ResetAnchors(f, now.time, truth[f].p_WP);
        ++stances_;
      }
      max_foot_slip_stance_ =
          std::max(max_foot_slip_stance_, (truth[f].p_WP - p0_[f]).head<2>().norm());
      max_foot_slip_ = std::max(max_foot_slip_, SlipOverWindow(f, now.time, truth[f].p_WP));
      max_foot_slide_ = std::max(max_foot_slide_, truth[f].slide - slide0_[f]);
    }
  }
  for (std::size_t f = 0; f < feet; ++f) was_touching_[f] = truth[f].touching;
  return true;
}

Verdict StandMonitor::Finish(const std::string& extra_violations, std::string* reason) const {
  if (fell_) {
    *reason = reason_;
    return Verdict::kFell;
  }
  if (!window_) {
    *reason = t_touch_ < 0.0 ? "the feet never all touched the ground"
                             : "the run ended before the evaluation window began";
    return Verdict::kFell;
  }
  std::string why;
  if (max_height_error_ > criteria_.height) why += "base height error; ";
  if (max_tilt_deg_ > criteria_.tilt_deg) why += "tilt; ";
  if (max_foot_slip_ > criteria_.slip) why += "foot slip; ";
  why += extra_violations;
  if (why.empty()) {
    reason->clear();
    return Verdict::kStood;
  }
  *reason = why.substr(0, why.size() >= 2 ? why.size() - 2 : why.size());
  return Verdict::kOutOfBounds;
}

}  // namespace stance::sim
