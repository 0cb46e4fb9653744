// The robot files of the repository and our quadruped's standing posture,
// shared by the model, estimator, simulator and stand tests.
#pragma once

#include <cmath>
#include <string>
#include <vector>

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
inline RobotState StandingQuadruped(const model::Model& model, double theta = 0.75) {
  RobotState s = model.MakeRobotState();
  for (const char* leg : {"LF", "RF", "LH", "RH"}) {
    s.q[model.JointIndex(std::string(leg) + "_HFE")] = theta;
    s.q[model.JointIndex(std::string(leg) + "_KFE")] = -2.0 * theta;
  }
  s.p_WB.z() = 2 * 0.22 * std::cos(theta) + 0.02;
  return s;
}

/// Whole-body rotational inertia about the robot's centre of mass at q = 0,
/// base frame = world [kg·m²], from the description alone (bodies placed by
/// the joints' X_PJ, parallel-axis theorem): what a repair must not change.
inline Matrix3 WholeBodyInertia(const model::RobotDescription& d) {
  std::vector<model::Isometry3> X_WB(d.bodies.size(), model::Isometry3::Identity());
  for (std::size_t k = 0; k < d.joints.size(); ++k) {
    X_WB[k + 1] = X_WB[static_cast<std::size_t>(d.joints[k].parent_body)] * d.joints[k].X_PJ;
  }
  double m = 0.0;
  Vector3 first = Vector3::Zero();
  for (std::size_t b = 0; b < d.bodies.size(); ++b) {
    m += d.bodies[b].mass;
    first += d.bodies[b].mass * (X_WB[b] * d.bodies[b].com_B);
  }
  const Vector3 com = first / m;
  Matrix3 I = Matrix3::Zero();
  for (std::size_t b = 0; b < d.bodies.size(); ++b) {
    const Matrix3 R = X_WB[b].linear();
    const Vector3 r = X_WB[b] * d.bodies[b].com_B - com;
    I += R * d.bodies[b].inertia_com_B * R.transpose() +
         d.bodies[b].mass * (r.squaredNorm() * Matrix3::Identity() - r * r.transpose());
  }
  return I;
}

/// The description as the file gave it: every ModelRepair undone (its
/// delta_inertia_B taken back off its body).
inline model::RobotDescription Unrepaired(model::RobotDescription d) {
  for (const model::ModelRepair& r : d.repairs) {
    for (model::BodyDescription& b : d.bodies) {
      if (b.link == r.body) b.inertia_com_B -= r.delta_inertia_B;
    }
  }
  return d;
}

}  // namespace stance::testing
