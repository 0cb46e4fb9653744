// Adding a RobotDescription's bodies to a Simbody matter subsystem, and
// converting between RobotState and a SimTK::State of such a system.
//
// Used by Model (the estimator's system: bodies + gravity) and by the
// simulator (bodies + gravity + contact and actuation forces), so both have
// the same q and u layout:
//
//   - base: MobilizedBody::Free on Ground, F = World, M = base frame B.
//     Simbody q[0..3] = quaternion (w, x, y, z) of R_WB, q[4..6] = p_WB;
//     u[0..2] = ω_WB in W, u[3..5] = v_WBo in W (angular first, then linear).
//   - joint k: MobilizedBody::Pin (revolute, continuous: rotation about the
//     common z of F and M) or Slider (prismatic: translation along x), with
//     F = X_PJ · R_a and M = R_a where R_a turns z (or x) onto the URDF axis,
//     so q = 0 puts the child link at its URDF origin and positive q turns or
//     moves about +axis. Simbody q[7 + k] and u[6 + k].
//
// Bodies are created in description order (parents first), which is what
// makes the indices above hold; AddBodies checks them after realizeTopology
// through CheckLayout.
#pragma once

#include <vector>

#include "stance/model/robot_description.hpp"
#include "stance/core/robot_state.hpp"
#include "stance/model/simbody.hpp"

namespace stance::model {

/// Adds every body of `description` to `matter`; returns the mobilized body of
/// each description body (same indexing as description.bodies).
std::vector<SimTK::MobilizedBodyIndex> AddBodies(const RobotDescription& description,
                                                 SimTK::SimbodyMatterSubsystem& matter);

/// Throws std::logic_error unless the realized-topology system has the q/u
/// layout documented above (7 + nq q's, 6 + nq u's, in order).
void CheckLayout(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                 const std::vector<SimTK::MobilizedBodyIndex>& bodies);

/// Writes time, q and u of `robot` into `state` (sizes must match: nq, nv).
/// The quaternion is normalized. Invalidates Simbody's Time stage.
void ToSimbody(const RobotState& robot, SimTK::State& state);

/// Reads time, base pose, q, v from `state` (resizes robot.q, robot.v if needed).
void FromSimbody(const SimTK::State& state, RobotState& robot);

/// SimTK ↔ Eigen helpers (copies).
inline Vector3 ToEigen(const SimTK::Vec3& v) { return Vector3(v[0], v[1], v[2]); }
inline SimTK::Vec3 ToSimTK(const Vector3& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }

}  // namespace stance::model
