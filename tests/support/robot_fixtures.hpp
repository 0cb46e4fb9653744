// The robot files of the repository and our quadruped's standing posture,
// shared by the model, estimator, simulator and stand tests.
#pragma once

#include <cmath>
#include <string>

#include "stance/model/model.hpp"

namespace stance::testing {

/// Absolute path of a file of the source tree.
inline std::string SourcePath(const std::string& relative) {
  return std::string(STANCE_SOURCE_DIR) + "/" + relative;
}
inline const std::string kQuadrupedUrdf = SourcePath("deploy/robots/quadruped.urdf");
inline const std::string kLargeQuadrupedUrdf = SourcePath("tests/data/quadruped_large.urdf");
inline const std::string kForeignQuadrupedUrdf = SourcePath("tests/data/foreign_quadruped.urdf");

/// Standing posture of deploy/robots/quadruped.urdf (HFE = θ, KFE = −2θ;
/// thigh and shank 0.22 m), base level at the height where the sphere feet
/// (radius 2 cm) just touch z = 0.
inline model::RobotState StandingQuadruped(const model::Model& model, double theta = 0.75) {
  model::RobotState s = model.MakeRobotState();
  for (const char* leg : {"LF", "RF", "LH", "RH"}) {
    s.q[model.JointIndex(std::string(leg) + "_HFE")] = theta;
    s.q[model.JointIndex(std::string(leg) + "_KFE")] = -2.0 * theta;
  }
  s.p_WB.z() = 2 * 0.22 * std::cos(theta) + 0.02;
  return s;
}

}  // namespace stance::testing
