// How a standing run is judged, shared by the in-process loop (stance-stand)
// and the simulator process (stance-sim), so both measure the same way.
//
// Fed once per tick with the simulator's state and contacts after the step:
//
//   landing     the first tick at whose end every foot touches the ground;
//   window      from `criteria.settle` seconds after landing to the end: the
//               largest base height error |z − z_nominal|, tilt (angle of the
//               base z axis from the vertical), horizontal motion of each
//               touching foot's contact point within one stance (since the
//               window began, or since the foot last touched down in it) and
//               friction-anchor drag (slide) are kept;
//   slip        the criterion is the contact point's motion over the last
//               `criteria.slip_window` seconds of its stance, so that a run
//               of half an hour is judged as a run of ten seconds is, not by
//               the creep it sums over the whole time: the distance from where
//               the contact point was one window earlier, or at the stance's
//               start when that is later (so within a window's time it is the
//               whole-stance slip, as before). "One window earlier" is an
//               anchor kept every tenth of a window (a preallocated ring per
//               foot), 0.9 to 1.0 windows old. slip_window 0: the whole stance;
//   fall        height error beyond criteria.fall_height or tilt beyond
//               criteria.fall_tilt_deg at any tick: the run should stop.
//
// Update() allocates nothing except when it detects the fall (the reason text).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stance/core/types.hpp"
#include "stance/core/robot_state.hpp"
#include "stance/sim/simulator.hpp"
#include "stance/config/stand_config.hpp"  // config::Criteria

namespace stance::sim {

enum class Verdict : std::uint32_t {
  kStood = 0,        ///< Every criterion held over the evaluation window.
  kOutOfBounds = 1,  ///< Did not fall, but a criterion was violated.
  kFell = 2,         ///< Beyond the fall limits (the run stopped early), or never landed.
  kDiverged = 3,     ///< The simulation produced non-finite numbers.
};
const char* ToString(Verdict verdict);

/// Angle between the base z axis and the world vertical [deg].
double TiltDeg(const Eigen::Quaterniond& q_WB);

class StandMonitor {
 public:
  StandMonitor(const config::Criteria& criteria, double nominal_height, Index num_feet);

  /// After tick k's step: `now` is the state at its end, `truth` the contacts
  /// over it. Returns false when the robot fell (fell() and reason() say so).
  bool Update(const RobotState& now, const std::vector<sim::FootContact>& truth);

  // This tick:
  double height_error() const { return height_error_; }  ///< |z − nominal| [m]
  double tilt_deg() const { return tilt_deg_; }
  int touching() const { return touching_; }  ///< Feet touching the ground.

  bool landed() const { return t_touch_ >= 0.0; }
  double touchdown_time() const { return t_touch_; }  ///< −1 before landing [s].
  bool in_window() const { return window_; }
  double window_start() const { return window_start_; }
  bool fell() const { return fell_; }
  /// Why the robot fell (empty while it has not).
  const std::string& reason() const { return reason_; }

  // Over the window:
  double max_height_error() const { return max_height_error_; }
  double max_tilt_deg() const { return max_tilt_deg_; }
  /// Largest horizontal motion of a foot's contact point over the last slip
  /// window of its stance: what criteria.slip bounds [m].
  double max_foot_slip() const { return max_foot_slip_; }
  /// The same over a whole stance (or since the window began) [m]: the
  /// creep of a long stand.
  double max_foot_slip_stance() const { return max_foot_slip_stance_; }
  double max_foot_slide() const { return max_foot_slide_; }
  double slip_window() const { return criteria_.slip_window; }  ///< [s]
  /// Touchdowns within the window (a walking robot's stances).
  long stances() const { return stances_; }

  /// The verdict at the end of a run that did not diverge: kFell when it fell
  /// or the window never began, else kStood unless a criterion (height, tilt,
  /// slip) was exceeded or `extra_violations` (the caller's own, "a; b; ")
  /// is non-empty: kOutOfBounds, with the violations in `reason`
  /// ("base height error; tilt; foot slip; <extra>", without the last "; ").
  Verdict Finish(const std::string& extra_violations, std::string* reason) const;

 private:
  static constexpr int kAnchorsPerWindow = 10;
  /// Restarts foot f's anchors at its contact point p at time t.
  void ResetAnchors(std::size_t f, double t, const Vector3& p);
  /// Keeps an anchor when one is due; returns the horizontal distance from
  /// p to foot f's oldest kept anchor [m].
  double SlipOverWindow(std::size_t f, double t, const Vector3& p);

  config::Criteria criteria_;
  double nominal_height_;
  /// Where each foot's contact point was, kAnchorsPerWindow a tenth of a
  /// window apart per foot, a ring each.
  std::vector<Vector3> anchors_;
  std::vector<int> anchor_count_;   ///< Anchors kept per foot (≤ kAnchorsPerWindow).
  std::vector<int> anchor_next_;    ///< Ring slot the next anchor overwrites.
  std::vector<double> anchor_due_;  ///< When the next anchor is kept [s].
  std::vector<Vector3> p0_;
  std::vector<double> slide0_;
  std::vector<bool> was_touching_;
  long stances_ = 0;
  double t_touch_ = -1.0;
  bool window_ = false;
  double window_start_ = 0.0;
  bool fell_ = false;
  std::string reason_;
  double height_error_ = 0.0, tilt_deg_ = 0.0;
  int touching_ = 0;
  double max_height_error_ = 0.0, max_tilt_deg_ = 0.0, max_foot_slip_ = 0.0,
         max_foot_slip_stance_ = 0.0, max_foot_slide_ = 0.0;
};

}  // namespace stance::sim
