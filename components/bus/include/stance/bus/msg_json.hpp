// The topic types as JSON, for people and scripts (stance-spy echo, replay
// results): every field, arrays cut to their counts (q to nq, M to nv × nv,
// z to 5n, ...). Not for the tick: builds a tree and allocates.
#pragma once

#include <nlohmann/json.hpp>

#include "stance/msg/stance.h"

namespace stance::bus {

nlohmann::json ToJson(const msg::TickHeader& header);
nlohmann::json ToJson(const msg::RobotState& state);
nlohmann::json ToJson(const msg::ContactProblem& problem);
nlohmann::json ToJson(const msg::ContactSolution& solution);
nlohmann::json ToJson(const msg::JointCommand& command);
nlohmann::json ToJson(const msg::StageReport& report);
nlohmann::json ToJson(const msg::MotionCommand& command);

}  // namespace stance::bus
