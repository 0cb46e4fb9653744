// SRDF <group_state> → StandingPose. See srdf.hpp.
#include "stance/model/srdf.hpp"

#include <tinyxml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <sstream>

namespace stance::model {
namespace {

/// The numbers of a value="..." attribute, separated by white space.
bool ParseValues(const char* text, std::vector<double>* values) {
  values->clear();
  std::istringstream in(text);
  std::string word;
  while (in >> word) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(word, &used);
    } catch (const std::exception&) {
      return false;
    }
    if (used != word.size() || !std::isfinite(x)) return false;
    values->push_back(x);
  }
  return !values->empty();
}

GroupState ReadGroupState(const TiXmlElement& element, const std::string& source) {
  GroupState state;
  const char* name = element.Attribute("name");
  const char* group = element.Attribute("group");
  if (name == nullptr || *name == '\0') {
    throw ModelError(source, "<group_state>", "has no name attribute");
  }
  state.name = name;
  state.group = group != nullptr ? group : "";
  const std::string where = "group_state '" + state.name + "'";
  for (const TiXmlElement* joint = element.FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const char* joint_name = joint->Attribute("name");
    const char* value = joint->Attribute("value");
    if (joint_name == nullptr || *joint_name == '\0') {
      throw ModelError(source, where, "<joint> has no name attribute");
    }
    const std::string element_name = where + ": joint '" + std::string(joint_name) + "'";
    std::vector<double> values;
    if (value == nullptr || !ParseValues(value, &values)) {
      throw ModelError(source, element_name,
                       "value must be finite numbers, got \"" +
                           std::string(value != nullptr ? value : "") + "\"");
    }
    if (values.size() != 1 && values.size() != 7) {
      throw ModelError(source, element_name,
                       "expected 1 value (a joint) or 7 (a floating base: x y z qx qy qz qw), "
                       "got " +
                           std::to_string(values.size()));
    }
    state.joints.emplace_back(joint_name, values);
  }
  return state;
}

}  // namespace

const GroupState* SrdfDescription::FindGroupState(const std::string& name) const {
  for (const GroupState& state : group_states) {
    if (state.name == name) return &state;
  }
  return nullptr;
}

SrdfDescription ParseSrdfString(const std::string& xml, const std::string& source) {
  TiXmlDocument document;
  document.Parse(xml.c_str());
  if (document.Error()) {
    throw ModelError(source, "",
                     "not valid XML: " + std::string(document.ErrorDesc()) + " (line " +
                         std::to_string(document.ErrorRow()) + ")");
  }
  const TiXmlElement* robot = document.RootElement();
  if (robot == nullptr || robot->ValueStr() != "robot") {
    throw ModelError(source, "", "not an SRDF: the root element must be <robot>");
  }
  SrdfDescription srdf;
  srdf.source = source;
  if (const char* name = robot->Attribute("name")) srdf.robot = name;
  for (const TiXmlElement* state = robot->FirstChildElement("group_state"); state != nullptr;
       state = state->NextSiblingElement("group_state")) {
    srdf.group_states.push_back(ReadGroupState(*state, source));
  }
  return srdf;
}

SrdfDescription ParseSrdfFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ModelError(path, "", "cannot open the file");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw ModelError(path, "", "cannot read the file");
  return ParseSrdfString(text.str(), path);
}

StandingPose StandingPoseFromSrdf(const SrdfDescription& srdf, const std::string& name,
                                  const RobotDescription& robot) {
  const GroupState* state = srdf.FindGroupState(name);
  if (state == nullptr) {
    std::string names;
    for (const GroupState& s : srdf.group_states) {
      names += std::string(names.empty() ? "" : ", ") + "'" + s.name + "'";
    }
    throw ModelError(srdf.source, "group_state '" + name + "'",
                     "not in the file; " + (names.empty() ? std::string("it has no group_state")
                                                          : "its group states: " + names));
  }
  StandingPose pose;
  const std::string where = "group_state '" + name + "'";
  for (const auto& [joint, values] : state->joints) {
    const std::string element = where + ": joint '" + joint + "'";
    if (values.size() == 7) {
      if (pose.base_height.has_value()) {
        throw ModelError(srdf.source, element, "a second floating-base joint");
      }
      pose.base_height = values[2];
      const Eigen::Quaterniond q(values[6], values[3], values[4], values[5]);
      if (q.norm() < 1e-9 || q.normalized().vec().norm() > 1e-6) {
        pose.warnings.push_back(srdf.source + ": " + element +
                                ": base orientation ignored; stance stands the base level");
      }
      continue;
    }
    if (robot.FindJoint(joint) < 0) {
      throw ModelError(
          srdf.source, element,
          "is not a moving joint of " + robot.source + " (robot '" + robot.name + "')");
    }
    pose.joint_angles[joint] = values[0];
  }
  return pose;
}

}  // namespace stance::model
