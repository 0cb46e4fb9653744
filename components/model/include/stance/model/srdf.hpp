// Named poses of an SRDF (the Semantic Robot Description Format of MoveIt,
// which Pinocchio reads too): the <group_state> elements, and the standing
// posture one of them gives a RobotDescription.
//
//   <group_state name="standing" group="all_legs">
//     <joint name="root_joint" value="0 0 0.235 0 0 0 1"/>   x y z qx qy qz qw
//     <joint name="FL_HFE" value="0.8"/>                      [rad or m]
//   </group_state>
//
// A joint with one value is a joint of the URDF. A joint with seven values is
// the floating base (a <virtual_joint type="floating"> in MoveIt, Pinocchio's
// root_joint): position [m] then quaternion (x, y, z, w) of the base in the
// world. Everything else in the file (groups, end effectors, disabled
// collisions) is ignored. Read with TinyXML, urdfdom's own XML parser.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "stance/model/robot_description.hpp"

namespace stance::model {

struct GroupState {
  std::string name;   ///< name="..."
  std::string group;  ///< group="..."
  /// Joint name → its values, in file order (1 value, or 7 for a floating joint).
  std::vector<std::pair<std::string, std::vector<double>>> joints;
};

struct SrdfDescription {
  std::string source;  ///< File name (or the name given to ParseSrdfString).
  std::string robot;   ///< <robot name="...">.
  std::vector<GroupState> group_states;
  /// The group state by name; nullptr when absent.
  const GroupState* FindGroupState(const std::string& name) const;
};

/// Reads and parses `path`. Throws ModelError naming the file and element.
SrdfDescription ParseSrdfFile(const std::string& path);

/// Parses SRDF text; `source` names it in messages. Throws ModelError.
SrdfDescription ParseSrdfString(const std::string& xml, const std::string& source);

/// A standing posture: joint angles by name and, when the group state gives
/// the floating base, the base height.
struct StandingPose {
  std::map<std::string, double> joint_angles;  ///< [rad or m], joints of the robot.
  std::optional<double> base_height;           ///< z of the base origin [m].
  std::vector<std::string> warnings;           ///< E.g. a tilted base orientation ignored.
};

/// The posture of group state `name` for `robot`. Throws ModelError naming
/// the SRDF and the joint when a joint is not a moving joint of the robot,
/// or listing the group states of the file when `name` is not one of them.
StandingPose StandingPoseFromSrdf(const SrdfDescription& srdf, const std::string& name,
                                  const RobotDescription& robot);

}  // namespace stance::model
