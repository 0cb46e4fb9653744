// What a robot config (deploy/robots/*.json, docs/stand-config.md) builds:
// the model, the standing posture at its nominal height, and the desired
// motion. Shared by the in-process loop (stance-stand) and the nodes that
// know the robot (simulator, estimator, actuation), so every process stands
// the robot the same way.
#pragma once

#include <string>
#include <vector>

#include "stance/estimator/desired_motion.hpp"
#include "stance/estimator/estimator.hpp"
#include "stance/model/model.hpp"
#include "stance/config/stand_config.hpp"

namespace stance::config {

struct RobotSetup {
  /// Loads the URDF and solves the posture. Throws model::ModelError or
  /// ConfigError (unknown joint names, a posture outside the joint limits,
  /// a base height that puts a foot into the ground).
  explicit RobotSetup(const StandConfig& config);

  StandConfig config;
  model::Model model;
  double height = 0.0;         ///< Nominal base height [m].
  std::vector<std::string> warnings;  ///< About the posture (e.g. an SRDF base height not used).
  RobotState nominal;   ///< Standing posture at `height`, at rest.
  estimator::DesiredMotion motion;  ///< config.motion about `nominal`.

  /// The estimator's settings of this config (h, ground, detection, gains).
  estimator::EstimatorParameters estimator_parameters() const;
};

}  // namespace stance::config
