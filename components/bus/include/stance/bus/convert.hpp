// Between the topic types of idl/stance.idl and the libraries' types. Pure
// (no DDS calls); no allocation once the destination's sizes match, so a
// node's tick stays allocation-free. Every FromMessage checks counts against
// the capacities and the expected sizes, and finiteness, and reports what is
// wrong by field name: a malformed message is counted and dropped, never used.
#pragma once

#include <string>
#include <vector>

#include "stance/contact/contact_problem.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/core/motion_command.hpp"
#include "stance/core/robot_state.hpp"
#include "stance/msg/stance.h"

namespace stance::bus {

/// Empty when the conversion succeeded; else which field failed and why
/// ("q: 13 joints, expected 12"). Static strings only: no allocation.
using ConvertError = const char*;
inline bool Ok(ConvertError e) { return e == nullptr; }

// --- RobotState (simulator → estimator, actuation) ---
/// Pose, joints and velocities; the header and the ground truth are the caller's.
ConvertError ToMessage(const RobotState& state, msg::RobotState& out);
/// Into `state` (q sized nq, v sized 6 + nq). Fails on a different nq, an
/// entry of p_WB, q or v not finite or beyond 1e10, a non-finite or
/// non-unit q_WB.
ConvertError FromMessage(const msg::RobotState& in, Index nq, RobotState& state);
/// The joint angles and velocities alone (actuation's safe mode), into `q`
/// and `qd` (nq ≤ MAX_JOINTS each); left as they were on a failure:
/// "robot_state: nq is not the robot's", "robot_state: q or v not finite or
/// beyond 1e10".
ConvertError JointsFromMessage(const msg::RobotState& in, Index nq, double* q, double* qd);

// --- ContactProblem (estimator → Phase I, Phase II) ---
/// `foot[i]` names contact i's foot (may be empty). Header and status: caller's.
ConvertError ToMessage(const contact::ContactProblem& problem, const std::vector<Index>& foot,
                       msg::ContactProblem& out);
ConvertError FromMessage(const msg::ContactProblem& in, contact::ContactProblem& problem);

// --- ContactSolution (Phase I → Phase II, actuation; Phase II → actuation) ---
void ToMessage(const contact::Phase1Result& result, msg::ContactSolution& out);
void ToMessage(const contact::Phase2Result& result, msg::ContactSolution& out);
/// The parts of a Phase I result that Phase II uses: status, z, x, objective.
ConvertError FromMessage(const msg::ContactSolution& in, contact::Phase1Result& result);
/// The first nq ≤ MAX_JOINTS entries of x (the joint torques, actuation's
/// input) into `x`; false when one of them is not finite (copied all the same).
bool CopyTorques(const msg::ContactSolution& in, Index nq, double* x);

// --- MotionCommand (a driver → estimator) ---
/// Gait and the velocity, height and attitude; sequence_number and source_ns are the caller's.
void ToMessage(const MotionCommand& command, msg::MotionCommand& out);
/// Fails on a gait that is not a Gait or a non-finite number,
/// naming the field ("yaw_rate: not a finite number"); `command` is then
/// left as it was. Limits are the planner's (GaitPlanner::SetCommand clamps).
ConvertError FromMessage(const msg::MotionCommand& in, MotionCommand& command);

/// Copies `n` values (n ≤ capacity checked by the caller).
template <class Array, class Vec>
inline void CopyOut(const Vec& from, Array& to) {
  for (Index i = 0; i < static_cast<Index>(from.size()); ++i) to[static_cast<std::size_t>(i)] = from[i];
  for (std::size_t i = static_cast<std::size_t>(from.size()); i < to.size(); ++i) to[i] = 0.0;
}

}  // namespace stance::bus
