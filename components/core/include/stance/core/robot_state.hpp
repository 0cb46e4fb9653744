// The state of a floating-base robot, in the layout every stance library uses
// (a vocabulary type: the model, the estimator, the simulator and the bus's
// conversions share it, so it lives in core).
//
// Generalized velocities (nv = 6 + nq), base first, angular then linear, both
// in the world frame W (this is Simbody's Free mobilizer layout with the
// mobilizer frames on World and on the base frame B):
//
//     v = [ ω_WB (3, W) [rad/s];  v_WBo (3, W) [m/s];  q̇ (nq) [rad/s, m/s] ]
//
// ω_WB is the base's angular velocity, v_WBo the velocity of the base frame's
// origin (not of its centre of mass). The joints follow the model's joint
// order (RobotDescription::joints). The base pose is (p_WB, q_WB); Simbody's
// own q vector additionally stores the quaternion, so Simbody's nq is 7 + nq
// while nu = nv.
#pragma once

#include <Eigen/Geometry>

#include "stance/core/types.hpp"

namespace stance {

struct RobotState {
  double time = 0.0;                                         ///< [s]
  Vector3 p_WB = Vector3::Zero();                            ///< Base origin in W [m].
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< Base orientation R_WB (unit).
  VectorX q;  ///< (nq) joint positions [rad, m], model joint order.
  VectorX v;  ///< (nv) generalized velocities, layout above.
};

}  // namespace stance
