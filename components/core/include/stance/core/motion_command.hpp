// What the robot is asked to do: a gait and a velocity command in the heading
// frame (stance/motion_command, stance-drive; the gait planner of
// estimator/gait.hpp realizes it). A vocabulary type: the estimator and the
// bus's conversions share it, so it lives in core.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace stance {

/// Values travel on the bus (MotionCommand.gait): never renumber.
enum class Gait : std::uint32_t { kStand = 0, kCrawl = 1, kTrot = 2 };

inline const char* ToString(Gait gait) {
  switch (gait) {
    case Gait::kStand: return "stand";
    case Gait::kCrawl: return "crawl";
    case Gait::kTrot: return "trot";
  }
  return "unknown";
}

/// Every gait by its ToString() name (config, command line, JSON).
inline const std::map<std::string, Gait>& GaitNames() {
  static const std::map<std::string, Gait> names{
      {"stand", Gait::kStand}, {"crawl", Gait::kCrawl}, {"trot", Gait::kTrot}};
  return names;
}

/// A gait and a velocity command, in the heading frame H (estimator/gait.hpp).
struct MotionCommand {
  Gait gait = Gait::kStand;
  double forward_speed = 0.0;  ///< along x_H [m/s]
  double lateral_speed = 0.0;  ///< along y_H (left) [m/s]
  double yaw_rate = 0.0;       ///< about world z [rad/s]
  /// Height of the base origin above the ground [m]; ≤ 0: the nominal height.
  double base_height = 0.0;
  double roll = 0.0;   ///< base roll in H [rad]
  double pitch = 0.0;  ///< base pitch in H [rad]
};

}  // namespace stance
