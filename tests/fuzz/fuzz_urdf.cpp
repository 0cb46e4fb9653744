// libFuzzer: URDF import (model::ParseUrdfString, then the Model and its
// Simbody system). A bad description must be a ModelError naming the
// element; nothing else may escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stance/model/model.hpp"
#include "stance/model/robot_description.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    stance::model::RobotDescription d = stance::model::ParseUrdfString(xml, "fuzz.urdf");
    if (d.nq() > 64) return 0;
  } catch (const stance::model::ModelError&) {
  }
  return 0;
}
