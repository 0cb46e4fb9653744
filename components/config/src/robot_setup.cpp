#include "stance/config/robot_setup.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "stance/model/srdf.hpp"

namespace stance::config {
namespace {

/// The URDF as the config says. An error of a URDF that a config file
/// named is reported against the config too, with the key that led there:
/// "a.json: feet.links: robot.urdf: link 'X': foot link not found in the
/// model", or "a.json: model: robot.urdf: cannot open the file".
model::Model LoadModel(const StandConfig& c) {
  model::LoadOptions options;
  options.feet = c.feet;
  options.inertia_policy = c.inertia_policy;
  options.max_repair_change = c.max_repair_change;
  try {
    return model::Model::FromUrdfFile(c.model_path, options);
  } catch (const model::ModelError& e) {
    // Only for a config file: stance-stand --urdf's defaults have none.
    if (c.source.empty() || c.source == c.model_path || c.source.rfind("defaults for ", 0) == 0) {
      throw;
    }
    const std::string what = e.what();
    const bool about_feet = what.find("foot") != std::string::npos;
    const char* key = !about_feet ? "model" : c.feet.links.empty() ? "feet" : "feet.links";
    throw model::ModelError(c.source, key, what);
  }
}

/// The SRDF's group state (when the config names one), then the config's own
/// joint angles over it. Sets *base_height from the SRDF when it gives one.
std::map<std::string, std::pair<double, std::string>> StandingAngles(
    const StandConfig& c, const model::Model& model, std::optional<double>* base_height,
    std::vector<std::string>* warnings) {
  std::map<std::string, std::pair<double, std::string>> angles;  // joint → angle, where from
  if (!c.srdf_path.empty()) {
    const model::StandingPose pose = model::StandingPoseFromSrdf(
        model::ParseSrdfFile(c.srdf_path), c.group_state, model.description());
    const std::string from = c.srdf_path + ": group_state '" + c.group_state + "': joint ";
    for (const auto& [name, angle] : pose.joint_angles) angles[name] = {angle, from + name};
    *base_height = pose.base_height;
    warnings->insert(warnings->end(), pose.warnings.begin(), pose.warnings.end());
  }
  for (const auto& [name, angle] : c.joint_angles) {
    if (model.JointIndex(name) < 0) {
      throw ConfigError(c.source + ": standing.joint_angles: joint '" + name + "' is not in " +
                        c.model_path);
    }
    angles[name] = {angle, c.source + ": standing.joint_angles." + name};
  }
  return angles;
}

/// Standing posture from the config, at the nominal base height.
RobotState NominalState(const StandConfig& c, const model::Model& model, double* height,
                               std::vector<std::string>* warnings) {
  RobotState s = model.MakeRobotState();
  std::optional<double> srdf_height;
  const auto angles = StandingAngles(c, model, &srdf_height, warnings);
  // Joints without an angle stand at 0, or, when 0 is outside their limits,
  // 10 % of their range inside the nearer limit.
  for (Index k = 0; k < model.nq(); ++k) {
    const double lower = model.lower_limits()[k], upper = model.upper_limits()[k];
    if (lower > 0.0) s.q[k] = lower + 0.1 * (upper - lower);
    if (upper < 0.0) s.q[k] = upper - 0.1 * (upper - lower);
  }
  for (const auto& [name, entry] : angles) {
    const Index k = model.JointIndex(name);
    const double angle = entry.first;
    if (angle < model.lower_limits()[k] || angle > model.upper_limits()[k]) {
      throw ConfigError(entry.second + ": " + std::to_string(angle) +
                        " is outside the joint's limits [" +
                        std::to_string(model.lower_limits()[k]) + ", " +
                        std::to_string(model.upper_limits()[k]) + "]");
    }
    s.q[k] = angle;
  }
  // Height at which the lowest foot sphere touches z = 0 (base level at z = 0 first).
  const std::vector<Vector3> feet = model.FootCentres(s);
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < feet.size(); ++k) {
    lowest = std::min(lowest, feet[k].z() - model.description().feet[k].radius);
  }
  const double touching = -lowest;
  // An SRDF's base height is for its tool's feet (often points at the foot
  // frames, not spheres): used when within 5 mm of touching, else reported.
  if (srdf_height && !c.base_height && std::abs(*srdf_height - touching) > 0.005) {
    warnings->push_back(c.srdf_path + ": group_state '" + c.group_state + "': base height " +
                        std::to_string(*srdf_height) + " m is " +
                        std::to_string(1e3 * (*srdf_height - touching)) +
                        " mm from the height at which the feet touch; standing at " +
                        std::to_string(touching) + " m (standing.base_height overrides)");
    srdf_height.reset();
  }
  *height = c.base_height.value_or(srdf_height.value_or(touching));
  if (*height < touching - 0.005) {
    const std::string from =
        c.base_height ? c.source + ": standing.base_height "
                      : c.srdf_path + ": group_state '" + c.group_state + "': base height ";
    throw ConfigError(from + std::to_string(*height) + " m puts a foot " +
                      std::to_string(1e3 * (touching - *height)) +
                      " mm into the ground (the feet touch at " + std::to_string(touching) + " m)");
  }
  s.p_WB.z() = *height;
  return s;
}

estimator::DesiredMotion MakeMotion(const StandConfig& c, const model::Model& model,
                                    const RobotState& nominal) {
  if (c.motion == MotionType::kSway) return estimator::DesiredMotion::Sway(model, nominal, c.sway);
  if (c.motion == MotionType::kCrawl || c.motion == MotionType::kTrot) {
    return estimator::DesiredMotion::Walk(model, nominal, c.simulator.ground_height, c.gait,
                                          c.walk, c.walk_start);
  }
  return estimator::DesiredMotion::Posture(nominal);
}

}  // namespace

RobotSetup::RobotSetup(const StandConfig& c)
    : config(c),
      model(LoadModel(c)),
      nominal(NominalState(c, model, &height, &warnings)),
      motion(MakeMotion(c, model, nominal)) {}

estimator::EstimatorParameters RobotSetup::estimator_parameters() const {
  estimator::EstimatorParameters ep;
  ep.h = config.h;
  ep.ground.mu = config.mu;
  ep.ground.height = config.simulator.ground_height;
  ep.detection = config.detection;
  ep.gains = config.gains;
  // The base task asks for no more horizontal acceleration than the friction
  // cone can give, with a margin: a motion beyond it is slowed, not slid.
  ep.base_task.max_horizontal_acceleration = config.max_horizontal_acceleration.value_or(
      0.7 * config.mu * model.description().gravity.norm());
  if (motion.planner() != nullptr) {
    // Walking: the base task works on any stance (a trot stands on two feet),
    // with softer gains.
    ep.base_task.min_contacts = 1;
    ep.base_task.gains = config.walk_base_gains;
  }
  return ep;
}

}  // namespace stance::config
