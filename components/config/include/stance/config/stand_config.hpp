// The configuration of a standing run (stance-stand --config FILE): which
// robot, how it stands, the ground, the desired motion, the controller and
// simulator settings, and the pass criteria. JSON; docs/stand-config.md
// documents every key. Unknown keys are errors (a typo must not silently
// fall back to a default).
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "stance/contact/phase1.hpp"
#include "stance/estimator/desired_motion.hpp"
#include "stance/estimator/estimator.hpp"
#include "stance/estimator/gait.hpp"
#include "stance/model/robot_description.hpp"
#include "stance/config/simulator_parameters.hpp"

namespace stance::config {

/// Bad configuration: what() names the file and the key ("a.json: standing.base_height: ...").
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class MotionType { kStand = 0, kSway = 1, kCrawl = 2, kTrot = 3 };
const char* ToString(MotionType type);
/// Every motion type by its ToString() name (config and command line).
const std::map<std::string, MotionType>& MotionTypeNames();

/// What counts as standing, measured from `settle` seconds after every foot
/// first touched the ground until the end.
struct Criteria {
  double height = 0.01;   ///< |base z − nominal| ≤ height [m]
  double tilt_deg = 1.0;  ///< angle between the base z axis and the vertical [deg]
  /// Horizontal motion of each foot's contact point from where it was
  /// slip_window earlier in its stance (or from touchdown, when later) [m].
  double slip = 0.001;
  /// The time over which slip is bounded [s]; 0: a whole stance. A long stand
  /// creeps (about 2 mm in 30 min under 1 % late commands) while holding
  /// still over any few seconds, which is what standing means to a user.
  double slip_window = 10.0;
  double settle = 0.25;   ///< [s]
  /// Beyond these the robot has fallen and the run stops early.
  double fall_height = 0.05;    ///< [m]
  double fall_tilt_deg = 20.0;  ///< [deg]
  /// Walking only: ‖achieved − commanded velocity‖ (forward and lateral, in
  /// the heading frame) ≤ speed_tolerance × ‖commanded‖ + 5 mm/s, and
  /// |yaw − planned yaw| ≤ heading_drift_deg, over the walk window.
  double speed_tolerance = 0.1;
  double heading_drift_deg = 5.0;
};

struct StandConfig {
  std::string source;      ///< The config file (or name), for messages.
  std::string model_path;  ///< URDF, resolved against the config's directory.
  model::FootOptions feet;
  /// Standing joint angles by joint name [rad, m]; joints not listed stand at 0.
  std::map<std::string, double> joint_angles;
  /// Nominal height of the base origin [m]; absent: the SRDF's, else the height
  /// at which the lowest foot sphere just touches the ground in the posture.
  std::optional<double> base_height;
  /// SRDF whose group state gives the standing posture (resolved against the
  /// config's directory; empty: none). joint_angles override its entries.
  std::string srdf_path;
  std::string group_state = "standing";
  /// What the URDF import does with non-physical inertias (docs/model.md).
  model::InertiaPolicy inertia_policy = model::InertiaPolicy::kRepair;
  double max_repair_change = 0.25;  ///< model::LoadOptions::max_repair_change.
  double mu = 0.8;           ///< Ground friction (simulator and controller).
  double duration = 10.0;    ///< Simulated time [s].
  double drop_height = 0.0;  ///< Start this much above the nominal height [m].
  MotionType motion = MotionType::kStand;
  estimator::SwayParameters sway;
  /// Crawl and trot: the planner's settings, the command it runs from
  /// `walk_start` [s] on (standing before), and the base task's gains.
  estimator::GaitParameters gait;
  MotionCommand walk;
  double walk_start = 1.0;
  estimator::PdGains walk_base_gains{100.0, 20.0};
  // Controller.
  double h = 0.001;  ///< Control period [s].
  estimator::PdGains gains;
  estimator::ContactDetection detection;
  bool phase2 = true;  ///< Run Phase II (else Phase I's torques are applied).
  /// Cap on the base task's horizontal acceleration [m/s²]; absent: 0.7 μ g
  /// (a motion beyond what friction gives is slowed, not slid).
  std::optional<double> max_horizontal_acceleration;
  /// Phase I's objective (phase1.hpp): tracking realizes the base motion.
  contact::Phase1Objective phase1_objective = contact::Phase1Objective::kTracking;
  // Simulator (h and μ are copied from above).
  sim::SimulatorParameters simulator;
  Criteria criteria;
};

/// Crawl or trot: a GaitPlanner drives the motion.
bool Walks(MotionType type);
/// Sets the motion type. To crawl or trot: the walk's gait, and, when the type
/// changes, that gait's default speed (0.1 or 0.3 m/s forward); from a
/// motion that does not walk, also the walking criteria (tilt 5°, slip 5 mm
/// per stance, height 2 cm).
void SetMotionType(MotionType type, StandConfig& c);

/// Parses JSON text. `source` names it in messages; relative model paths are
/// resolved against `base_dir`. Throws ConfigError.
StandConfig ParseStandConfig(const std::string& json_text, const std::string& source,
                             const std::string& base_dir);

/// Reads and parses a config file (the library's one file read besides the
/// URDF). Throws ConfigError.
StandConfig LoadStandConfigFile(const std::string& path);

/// The config of a robot known only by its URDF: every value defaulted (what
/// `stance-stand --urdf FILE` runs). Relative paths stay relative to the
/// working directory.
StandConfig DefaultStandConfig(const std::string& urdf_path);

/// The robot every program uses by default: robots/quadruped.json of the data
/// folder (core/data_files.hpp; deploy/robots/quadruped.json in the source tree).
std::string DefaultConfigPath();

}  // namespace stance::config
