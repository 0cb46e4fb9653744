// The motion layer for walking: a velocity command (the field's twist
// convention, in the heading frame) → a base trajectory, a contact schedule
// and swing-foot trajectories, per tick, for the estimator's base and swing
// tasks (estimator.hpp).
//
//  - Heading frame H: the base's desired yaw ψ about world z, origin under the
//    base. Commands are in H: forward (x_H), lateral (y_H, left), yaw rate.
//  - Base reference: the commanded velocity, ramped at `max_acceleration`
//    (and the yaw rate at `max_yaw_acceleration`), integrated into a desired
//    position and yaw; the height and roll/pitch from the command. The
//    desired position is kept within `max_lead` of the measured base: a base
//    that cannot follow (slipping at low μ, a push) is waited for, so the
//    motion slows down instead of the feet sliding.
//  - Contact schedule: a cyclic clock of period T; foot k swings while the
//    phase φ ∈ [o_k, o_k + 1 − duty). Trot: diagonal pairs half a period
//    apart. Crawl: one leg at a time (LH, LF, RH, RF), duty > 3/4 so that four
//    feet stand between swings, while the base shifts toward the support
//    triangle of the next swing (statically stable: the base goes
//    `crawl_shift` of the way from its path to the centroid of the three
//    feet that stand while the leg swings, measured where they stand).
//  - Swing: from the lift-off point to the foothold, minimum-jerk in x, y and
//    in the height change, plus a bump b(τ) = 64 τ³(1 − τ)³ of `step_height`
//    (zero velocity and acceleration at both ends). Foothold (Raibert): the
//    foot's neutral point under its hip at touchdown + v T_stance / 2 +
//    placement_gain (v_measured − v_desired), the neutral point turned by the
//    yaw over half a stance; `touchdown_depth` below the ground.
//  - Touchdown and lift-off use the estimator's contact detection: a foot
//    touching after `early_touchdown` of its swing lands at once (early
//    touchdown); a foot not touching at the end of its swing keeps descending
//    at `late_touchdown_speed` until it does (late touchdown); a foot is in
//    swing, hence out of the contact problem, from its lift-off time on.
//  - Stopping: with the gait kStand no new swing starts; swings in flight land.
//
// Construction allocates and validates (std::invalid_argument naming the
// parameter); Update() allocates nothing.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "stance/core/motion_command.hpp"  // Gait, MotionCommand
#include "stance/core/types.hpp"
#include "stance/estimator/desired_motion.hpp"

namespace stance::estimator {

/// Heading ψ of an orientation: the angle of its x axis about world z,
/// projected on the horizontal plane [rad], in (−π, π].
double Yaw(const Eigen::Quaterniond& q_WB);

struct GaitTiming {
  double period = 0.4;  ///< T [s]
  double duty = 0.55;   ///< fraction of T a foot stands, in (0, 1)
};

struct GaitParameters {
  GaitTiming trot{0.4, 0.55};
  GaitTiming crawl{4.0, 0.85};
  double step_height = 0.05;           ///< swing apex above the straight line [m]
  double max_speed = 0.6;              ///< |v| commanded, clamped [m/s]
  double max_yaw_rate = 1.0;           ///< [rad/s]
  double max_acceleration = 0.5;       ///< of the commanded velocity [m/s²]
  double max_yaw_acceleration = 1.0;   ///< [rad/s²]
  double max_height_rate = 0.05;       ///< of the commanded height [m/s]
  double max_lead = 0.03;              ///< desired base ahead of the measured one, at most [m]
  double placement_gain = 0.05;        ///< Raibert velocity feedback [s]
  double touchdown_depth = 0.0;        ///< foothold below the touching height [m]
  double early_touchdown = 0.6;        ///< fraction of the swing after which a touch lands
  double late_touchdown_speed = 0.05;  ///< descent after the swing's end [m/s]
  double crawl_shift = 0.4;            ///< of the way to the support triangle's centroid

  const GaitTiming& timing(Gait gait) const { return gait == Gait::kCrawl ? crawl : trot; }
  /// Four-foot support between two crawl swings [s]: (1/4 − (1 − duty)) T.
  double crawl_gap() const { return (0.25 - (1.0 - crawl.duty)) * crawl.period; }
};

/// What the planner is told about each foot every tick (the estimator's
/// detection of the last tick and the measured sphere centre).
struct FootFeedback {
  bool touching = false;
  Vector3 p_WC = Vector3::Zero();  ///< [m]
};

class GaitPlanner {
 public:
  /// `nominal_feet_B` (4 entries): the feet's sphere centres in the base
  /// frame at the standing posture; their signs of x (front) and y (left) name
  /// the legs. `nominal_height`: world z of the base origin standing [m];
  /// `touch_height` (4): world z of each sphere centre when it touches [m].
  /// `ground_height`: world z of the ground [m].
  GaitPlanner(const GaitParameters& params, const std::vector<Vector3>& nominal_feet_B,
              const std::vector<double>& touch_height, double nominal_height,
              double ground_height);

  /// The command in force from the next Update() on (clamped to the limits).
  void SetCommand(const MotionCommand& command);
  const MotionCommand& command() const { return command_; }
  Gait gait() const { return running_; }

  /// One tick at time t [s]: measured base pose (p_WB, q_WB) and velocity
  /// v_WB (world) and the feet → `out`'s base reference (has_base, p, v, a,
  /// q, ω, ω̇) and `out.feet` (resized to 4 the first time). Joint references
  /// in `out` are left as they are. The first call starts the plan where the
  /// base is (position and yaw; the height then moves to the nominal one at
  /// max_height_rate), so a planner started late (a swapped-in stage) does
  /// not pull the robot back to where the run began.
  void Update(double t, const Vector3& p_WB, const Eigen::Quaterniond& q_WB, const Vector3& v_WB,
              const std::vector<FootFeedback>& feet, MotionSample& out);

  /// Desired forward speed now (ramped) [m/s] and heading ψ [rad].
  double desired_forward_speed() const { return v_H_.x(); }
  double desired_yaw() const { return yaw_; }
  /// Feet that landed early / late, and swings started, since construction.
  long early_touchdowns() const { return early_; }
  long late_touchdowns() const { return late_; }
  long swings() const { return swings_; }

 private:
  struct Leg {
    Vector2 neutral_B = Vector2::Zero();  // nominal foot x, y in the base frame
    bool front = false, left = false;
    double touch_height = 0.0;
    double offset = 0.0;  // swing start in the cycle of the running gait
    long last_cycle = -1000000;  // cycle of the last swing started
    FootPhase phase = FootPhase::kStance;
    double lift_time = 0.0, duration = 0.0;
    Vector3 from = Vector3::Zero(), to = Vector3::Zero();
    bool late = false;
  };
  void StartSwing(Leg& leg, double t, double duration, const Vector3& p_WC, const Vector3& v_WB);
  void SwingReference(const Leg& leg, double t, FootReference& ref) const;
  void SetOffsets(Gait gait);
  /// Crawl base shift (world frame, added to the base path p_des) at clock
  /// time u = (t − start)/T [cycles], and its first and second time
  /// derivatives, toward the centroid of the three feet that stand during
  /// the current or next swing (a swinging foot counts at its foothold);
  /// `feet`: where each foot stands; v_W, a_W: the path's velocity and
  /// acceleration.
  void CrawlShift(double u, const Vector2* feet, const Vector2& v_W, const Vector2& a_W,
                  Vector2* s, Vector2* ds, Vector2* dds) const;
  // Update's steps, in order.
  /// Gait changes: stop first (swings in flight land), then start the new one.
  void SwitchGait(double t);
  /// The base's velocity, yaw rate and height references ramped over dt [s]
  /// toward the command's (zero when not `walking`), yaw_ and p_des_
  /// advanced; the yaw acceleration [rad/s²] and height rate [m/s] out.
  /// Returns the base path's horizontal velocity in the world frame [m/s].
  Vector2 RampBase(double dt, bool walking, double* yaw_acceleration, double* height_rate);
  /// The base shift added to the path (world frame) [m] and its first and
  /// second time derivatives: the crawl's (CrawlShift), the return of a
  /// stopped crawl's to zero over one gap, or zero.
  void BaseShift(double t, const Vector2& v_W, const std::vector<FootFeedback>& feet, Vector2* s,
                 Vector2* ds, Vector2* dds) const;
  /// Contact schedule and swings: each leg's phase and its reference in
  /// out.feet.
  void ScheduleFeet(double t, bool walking, const Vector3& v_WB,
                    const std::vector<FootFeedback>& feet, MotionSample& out);

  GaitParameters params_;
  std::vector<Leg> legs_;
  double nominal_height_, ground_height_;
  MotionCommand command_;
  Gait running_ = Gait::kStand;
  double clock_start_ = 0.0;
  bool started_ = false;
  double last_t_ = 0.0;
  Vector3 p_des_;       // desired base position without the crawl shift
  double yaw_ = 0.0;    // ψ
  double yaw_rate_ = 0.0;
  Vector2 v_H_ = Vector2::Zero();  // ramped command velocity in H
  Vector2 a_H_ = Vector2::Zero();  // its ramp acceleration
  double height_ = 0.0;
  // Shift of a stopped crawl, returned to zero over one gap from stop_time_.
  Vector2 shift_ = Vector2::Zero();  // the last tick's crawl shift (world)
  Vector2 stop_shift_ = Vector2::Zero();
  double stop_time_ = -1e9;
  long early_ = 0, late_ = 0, swings_ = 0;
};

}  // namespace stance::estimator
