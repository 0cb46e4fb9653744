// GaitPlanner: command → base trajectory, contact schedule, swing feet (gait.hpp).
#include "stance/estimator/gait.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stance::estimator {
namespace {

/// Minimum-jerk blend s(x) = 10x³ − 15x⁴ + 6x⁵ on [0, 1] and its derivatives.
void MinimumJerk(double x, double* s, double* ds, double* dds) {
  x = std::clamp(x, 0.0, 1.0);
  const double x2 = x * x, x3 = x2 * x;
  *s = x3 * (10.0 - 15.0 * x + 6.0 * x2);
  *ds = 30.0 * x2 * (1.0 - x) * (1.0 - x);
  *dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
}

/// Swing bump b(x) = 64 x³(1 − x)³ (apex 1 at x = ½) and its derivatives.
void Bump(double x, double* b, double* db, double* ddb) {
  x = std::clamp(x, 0.0, 1.0);
  const double y = 1.0 - x;
  *b = 64.0 * x * x * x * y * y * y;
  *db = 192.0 * x * x * y * y * (1.0 - 2.0 * x);
  *ddb = 384.0 * x * y * ((1.0 - 2.0 * x) * (1.0 - 2.0 * x) - x * y);
}

Vector2 Rotate(double yaw, const Vector2& v) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vector2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

double Fraction(double x) { return x - std::floor(x); }

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("GaitParameters: " + what);
}

}  // namespace

double Yaw(const Eigen::Quaterniond& q_WB) {
  const Vector3 x_axis = q_WB.normalized().toRotationMatrix().col(0);
  return std::atan2(x_axis.y(), x_axis.x());
}

GaitPlanner::GaitPlanner(const GaitParameters& params, const std::vector<Vector3>& nominal_feet_B,
                         const std::vector<double>& touch_height, double nominal_height,
                         double ground_height)
    : params_(params),
      nominal_height_(nominal_height),
      ground_height_(ground_height),
      p_des_(Vector3::Zero()) {
  const GaitParameters& p = params_;
  Require(p.trot.period > 0.0 && p.trot.duty > 0.0 && p.trot.duty < 1.0,
          "trot: period > 0 and duty in (0, 1)");
  Require(p.crawl.period > 0.0 && p.crawl.duty > 0.75 && p.crawl.duty < 1.0,
          "crawl: period > 0 and duty in (0.75, 1) (four feet stand between swings)");
  Require(p.step_height >= 0.0, "step_height >= 0");
  Require(p.max_speed >= 0.0 && p.max_yaw_rate >= 0.0, "max_speed, max_yaw_rate >= 0");
  Require(p.max_acceleration > 0.0 && p.max_yaw_acceleration > 0.0 && p.max_height_rate > 0.0,
          "max_acceleration, max_yaw_acceleration, max_height_rate > 0");
  Require(p.max_lead > 0.0, "max_lead > 0");
  Require(p.early_touchdown >= 0.0 && p.early_touchdown <= 1.0, "early_touchdown in [0, 1]");
  Require(p.late_touchdown_speed > 0.0, "late_touchdown_speed > 0");
  Require(p.crawl_shift >= 0.0 && p.crawl_shift <= 1.0, "crawl_shift in [0, 1]");
  if (nominal_feet_B.size() != 4 || touch_height.size() != 4) {
    throw std::invalid_argument("GaitPlanner: gaits need exactly 4 feet, the model has " +
                                std::to_string(nominal_feet_B.size()));
  }
  legs_.resize(4);
  int quadrants = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    Leg& leg = legs_[k];
    leg.neutral_B = nominal_feet_B[k].head<2>();
    leg.front = leg.neutral_B.x() > 0.0;
    leg.left = leg.neutral_B.y() > 0.0;
    leg.touch_height = touch_height[k];
    quadrants |= 1 << ((leg.front ? 2 : 0) + (leg.left ? 1 : 0));
  }
  if (quadrants != 0xF) {
    throw std::invalid_argument(
        "GaitPlanner: expected one foot in each quadrant of the base frame (front/hind x, "
        "left/right y) at the standing posture");
  }
}

void GaitPlanner::SetCommand(const MotionCommand& command) {
  command_ = command;
  // A non-finite entry is taken as 0 (and the rest of the command kept).
  const auto finite = [](double x) { return std::isfinite(x) ? x : 0.0; };
  Vector2 v(finite(command.forward_speed), finite(command.lateral_speed));
  if (v.norm() > params_.max_speed) v *= params_.max_speed / v.norm();
  command_.forward_speed = v.x();
  command_.lateral_speed = v.y();
  const double w = std::isfinite(command.yaw_rate) ? command.yaw_rate : 0.0;
  command_.yaw_rate = std::clamp(w, -params_.max_yaw_rate, params_.max_yaw_rate);
  if (!std::isfinite(command_.base_height)) command_.base_height = 0.0;
  command_.roll = std::isfinite(command.roll) ? std::clamp(command.roll, -0.5, 0.5) : 0.0;
  command_.pitch = std::isfinite(command.pitch) ? std::clamp(command.pitch, -0.5, 0.5) : 0.0;
}

void GaitPlanner::SetOffsets(Gait gait) {
  for (Leg& leg : legs_) {
    if (gait == Gait::kTrot) {
      leg.offset = leg.front == leg.left ? 0.0 : 0.5;  // LF + RH, then RF + LH
    } else {  // crawl: LH, LF, RH, RF
      leg.offset = leg.left ? (leg.front ? 0.25 : 0.0) : (leg.front ? 0.75 : 0.5);
    }
    leg.last_cycle = -1000000;
  }
}

void GaitPlanner::CrawlShift(double u, const Vector2* feet, const Vector2& v_W, const Vector2& a_W,
                             Vector2* s, Vector2* ds, Vector2* dds) const {
  const double T = params_.crawl.period;
  const double swing = 1.0 - params_.crawl.duty, gap = 0.25 - swing;
  // Shift while leg k swings: toward the centroid c_k of the other three,
  // s_k = κ (c_k − p_des), so ṡ_k = −κ v and s̈_k = −κ a (c_k stands still).
  const double kappa = params_.crawl_shift;
  const auto shift_for = [&](double offset) {
    Vector2 centroid = Vector2::Zero();
    for (std::size_t k = 0; k < legs_.size(); ++k) {
      if (std::abs(legs_[k].offset - offset) > 1e-9) centroid += feet[k] / 3.0;
    }
    return Vector2(kappa * (centroid - p_des_.head<2>()));
  };
  Vector2 from = Vector2::Zero(), to = Vector2::Zero();
  Vector2 d_from = Vector2::Zero(), dd_from = Vector2::Zero();
  double x = 1.0;
  if (u < 0.0) {  // lead-in: from the path toward the first swing's triangle
    to = shift_for(0.0);
    x = (u + gap) / gap;
  } else {
    const double phi = Fraction(u);
    const int slot = std::min(3, static_cast<int>(std::floor(phi / 0.25)));
    from = shift_for(0.25 * slot);
    to = shift_for(0.25 * ((slot + 1) % 4));
    d_from = -kappa * v_W;
    dd_from = -kappa * a_W;
    const double in_slot = phi - 0.25 * slot;
    x = in_slot < swing ? 0.0 : (in_slot - swing) / gap;
  }
  double b, db, ddb;
  MinimumJerk(x, &b, &db, &ddb);
  const Vector2 d_to = -kappa * v_W, dd_to = -kappa * a_W;
  *s = from + (to - from) * b;
  *ds = d_from + (d_to - d_from) * b + (to - from) * (db / (gap * T));
  *dds = dd_from + (dd_to - dd_from) * b + 2.0 * (d_to - d_from) * (db / (gap * T)) +
         (to - from) * (ddb / (gap * T * gap * T));
}

void GaitPlanner::StartSwing(Leg& leg, double t, double duration, const Vector3& p_WC,
                             const Vector3& v_WB) {
  const GaitTiming& g = params_.timing(running_);
  const double stance_time = g.duty * g.period;
  leg.phase = FootPhase::kSwing;
  leg.lift_time = t;
  leg.duration = duration;
  leg.late = false;
  leg.from = p_WC;
  const Vector2 v_des = Rotate(yaw_, v_H_);
  const Vector2 base_at_touchdown = p_des_.head<2>() + v_des * duration;
  const double yaw_neutral = yaw_ + yaw_rate_ * (duration + 0.5 * stance_time);
  Vector2 foothold = base_at_touchdown + Rotate(yaw_neutral, leg.neutral_B) +
                     v_des * (0.5 * stance_time) +
                     params_.placement_gain * (v_WB.head<2>() - v_des);
  leg.to << foothold, leg.touch_height - params_.touchdown_depth;
  ++swings_;
}

void GaitPlanner::SwingReference(const Leg& leg, double t, FootReference& ref) const {
  ref.phase = FootPhase::kSwing;
  const double elapsed = t - leg.lift_time;
  if (elapsed >= leg.duration) {  // late touchdown: keep descending
    const double below = std::min(0.1, params_.late_touchdown_speed * (elapsed - leg.duration));
    ref.p_WC = leg.to - Vector3::UnitZ() * below;
    ref.v_WC = below < 0.1 ? Vector3(-Vector3::UnitZ() * params_.late_touchdown_speed)
                           : Vector3::Zero();
    ref.a_WC.setZero();
    return;
  }
  const double d = leg.duration, x = elapsed / d;
  double s, ds, dds, b, db, ddb;
  MinimumJerk(x, &s, &ds, &dds);
  Bump(x, &b, &db, &ddb);
  const Vector3 delta = leg.to - leg.from;
  const double H = params_.step_height;
  ref.p_WC = leg.from + delta * s + Vector3::UnitZ() * (H * b);
  ref.v_WC = (delta * ds + Vector3::UnitZ() * (H * db)) / d;
  ref.a_WC = (delta * dds + Vector3::UnitZ() * (H * ddb)) / (d * d);
}

void GaitPlanner::Update(double t, const Vector3& p_WB, const Eigen::Quaterniond& q_WB,
                         const Vector3& v_WB, const std::vector<FootFeedback>& feet,
                         MotionSample& out) {
  const double dt = started_ ? std::max(0.0, t - last_t_) : 0.0;
  if (!started_) {
    p_des_ = p_WB;
    height_ = p_WB.z();
    yaw_ = Yaw(q_WB);
  }
  started_ = true;
  last_t_ = t;
  if (out.feet.size() != legs_.size()) out.feet.resize(legs_.size());

  SwitchGait(t);
  const bool walking = running_ != Gait::kStand;
  double yaw_acceleration = 0.0, height_rate = 0.0;
  const Vector2 v_W = RampBase(dt, walking, &yaw_acceleration, &height_rate);
  Vector2 s = Vector2::Zero(), ds = Vector2::Zero(), dds = Vector2::Zero();
  BaseShift(t, v_W, feet, &s, &ds, &dds);
  shift_ = s;
  // The reference (with the shift) stays within max_lead of the base.
  const Vector2& s_W = s;
  const Vector2 lead = p_des_.head<2>() + s_W - p_WB.head<2>();
  if (lead.norm() > params_.max_lead) {
    p_des_.head<2>() = p_WB.head<2>() + lead * (params_.max_lead / lead.norm()) - s_W;
  }

  out.has_base = true;
  out.p_WB << p_des_.head<2>() + s_W, height_;
  out.v_WB << v_W + ds, height_rate;
  out.a_WB << Rotate(yaw_, a_H_) + dds, 0.0;
  out.q_WB = Eigen::AngleAxisd(yaw_, Vector3::UnitZ()) *
             Eigen::AngleAxisd(command_.pitch, Vector3::UnitY()) *
             Eigen::AngleAxisd(command_.roll, Vector3::UnitX());
  out.w_WB = Vector3(0.0, 0.0, yaw_rate_);
  out.dw_WB = Vector3(0.0, 0.0, yaw_acceleration);

  ScheduleFeet(t, walking, v_WB, feet, out);
}

void GaitPlanner::SwitchGait(double t) {
  // Gait changes: stop first (swings in flight land), then start the new one.
  bool all_stand = true;
  for (const Leg& leg : legs_) all_stand = all_stand && leg.phase == FootPhase::kStance;
  if (command_.gait != running_) {
    if (running_ != Gait::kStand) {
      if (running_ == Gait::kCrawl) {
        stop_shift_ = shift_;  // the last tick's, returned to zero over one gap
        stop_time_ = t;
      }
      running_ = Gait::kStand;
    } else if (all_stand) {
      running_ = command_.gait;
      SetOffsets(running_);
      // A crawl starts with one gap of four-foot support to shift the base.
      const double lead = running_ == Gait::kCrawl ? params_.crawl_gap() : 0.0;
      clock_start_ = t + lead;
      stop_shift_.setZero();
    }
  }
}

Vector2 GaitPlanner::RampBase(double dt, bool walking, double* yaw_acceleration,
                              double* height_rate) {
  // Base velocity, yaw and height references, ramped.
  const Vector2 v_target =
      walking ? Vector2(command_.forward_speed, command_.lateral_speed) : Vector2::Zero();
  const double w_target = walking ? command_.yaw_rate : 0.0;
  a_H_.setZero();
  if (dt > 0.0) {
    const Vector2 dv = v_target - v_H_;
    const double step = params_.max_acceleration * dt;
    const Vector2 applied = dv.norm() > step ? Vector2(dv * (step / dv.norm())) : dv;
    v_H_ += applied;
    a_H_ = applied / dt;
  }
  if (dt > 0.0) {
    const double dw = w_target - yaw_rate_;
    const double step = params_.max_yaw_acceleration * dt;
    const double applied = std::clamp(dw, -step, step);
    yaw_rate_ += applied;
    *yaw_acceleration = applied / dt;
  }
  yaw_ += yaw_rate_ * dt;
  const Vector2 v_W = Rotate(yaw_, v_H_);
  p_des_.head<2>() += v_W * dt;
  const double height_target =
      command_.base_height > 0.0 ? ground_height_ + command_.base_height : nominal_height_;
  if (dt > 0.0) {
    const double step = params_.max_height_rate * dt;
    const double applied = std::clamp(height_target - height_, -step, step);
    height_ += applied;
    *height_rate = applied / dt;
  }
  p_des_.z() = height_;
  return v_W;
}

void GaitPlanner::BaseShift(double t, const Vector2& v_W, const std::vector<FootFeedback>& feet,
                            Vector2* s, Vector2* ds, Vector2* dds) const {
  // Crawl shift (statically stable crawl), or the return of a stopped one.
  if (running_ == Gait::kCrawl) {
    Vector2 stand[4];
    for (std::size_t k = 0; k < legs_.size(); ++k) {
      stand[k] = legs_[k].phase == FootPhase::kSwing ? Vector2(legs_[k].to.head<2>())
                                                      : Vector2(feet[k].p_WC.head<2>());
    }
    CrawlShift((t - clock_start_) / params_.crawl.period, stand, v_W, Rotate(yaw_, a_H_), s, ds, dds);
  } else if (t - stop_time_ < params_.crawl_gap()) {
    const double gap = params_.crawl_gap();
    double b, db, ddb;
    MinimumJerk((t - stop_time_) / gap, &b, &db, &ddb);
    *s = stop_shift_ * (1.0 - b);
    *ds = -stop_shift_ * (db / gap);
    *dds = -stop_shift_ * (ddb / (gap * gap));
  }
}

void GaitPlanner::ScheduleFeet(double t, bool walking, const Vector3& v_WB,
                               const std::vector<FootFeedback>& feet, MotionSample& out) {
  // Contact schedule and swings.
  const GaitTiming& g = params_.timing(running_);
  const double swing_fraction = 1.0 - g.duty;
  const double u = (t - clock_start_) / g.period;
  for (std::size_t k = 0; k < legs_.size(); ++k) {
    Leg& leg = legs_[k];
    const FootFeedback& foot = feet[k];
    if (leg.phase == FootPhase::kSwing) {
      const double x = (t - leg.lift_time) / leg.duration;
      if (foot.touching && x >= params_.early_touchdown) {
        if (x < 1.0) ++early_;
        if (leg.late) ++late_;
        leg.phase = FootPhase::kStance;
      } else if (x >= 1.0) {
        leg.late = true;
      }
    } else if (walking && u >= 0.0) {
      const double since = u - leg.offset;
      const long cycle = static_cast<long>(std::floor(since));
      const double in_window = (since - static_cast<double>(cycle)) / swing_fraction;
      if (in_window < 0.5 && cycle != leg.last_cycle) {
        leg.last_cycle = cycle;
        StartSwing(leg, t, (1.0 - in_window) * swing_fraction * g.period, foot.p_WC, v_WB);
      }
    }
    FootReference& ref = out.feet[k];
    if (leg.phase == FootPhase::kSwing) {
      SwingReference(leg, t, ref);
    } else {
      ref.phase = FootPhase::kStance;
      ref.p_WC = foot.p_WC;
      ref.v_WC.setZero();
      ref.a_WC.setZero();
    }
  }
}

}  // namespace stance::estimator
