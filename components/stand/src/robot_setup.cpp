#include "stance/stand/robot_setup.hpp"

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace stance::stand {
namespace {

model::Model LoadModel(const StandConfig& c) {
  model::LoadOptions options;
  options.feet = c.feet;
  return model::Model::FromUrdfFile(c.model_path, options);
}

/// Standing posture from the config, at the nominal base height.
model::RobotState NominalState(const StandConfig& c, const model::Model& model, double* height) {
  model::RobotState s = model.MakeRobotState();
  for (const auto& [name, angle] : c.joint_angles) {
    const Index k = model.JointIndex(name);
    if (k < 0) {
      throw ConfigError(c.source + ": standing.joint_angles: joint '" + name + "' is not in " +
                        c.model_path);
    }
    if (angle < model.lower_limits()[k] || angle > model.upper_limits()[k]) {
      throw ConfigError(c.source + ": standing.joint_angles." + name + ": " +
                        std::to_string(angle) + " is outside the joint's limits [" +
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
  *height = c.base_height.value_or(touching);
  if (*height < touching - 0.005) {
    throw ConfigError(c.source + ": standing.base_height " + std::to_string(*height) +
                      " m puts a foot " + std::to_string(1e3 * (touching - *height)) +
                      " mm into the ground (the feet touch at " + std::to_string(touching) + " m)");
  }
  s.p_WB.z() = *height;
  return s;
}

estimator::DesiredMotion MakeMotion(const StandConfig& c, const model::Model& model,
                                    const model::RobotState& nominal) {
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
      nominal(NominalState(c, model, &height)),
      motion(MakeMotion(c, model, nominal)) {}

estimator::EstimatorParameters RobotSetup::estimator_parameters() const {
  estimator::EstimatorParameters ep;
  ep.h = config.h;
  ep.ground.mu = config.mu;
  ep.ground.height = config.simulator.ground_height;
  ep.detection = config.detection;
  ep.gains = config.gains;
  if (motion.planner() != nullptr) {
    // Walking: the base task works on any stance (a trot stands on two feet),
    // with softer gains, and asks for no more horizontal acceleration than
    // the friction cone can give with a margin (slow down rather than slide).
    ep.base_task.min_contacts = 1;
    ep.base_task.gains = config.walk_base_gains;
    ep.base_task.max_horizontal_acceleration =
        0.7 * config.mu * model.description().gravity.norm();
  }
  return ep;
}

}  // namespace stance::stand
