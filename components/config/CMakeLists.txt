# stance_config: what a robot config file (deploy/robots/*.json,
# docs/stand-config.md) says, and what it builds (RobotSetup: the model, the
# standing posture, the desired motion). Used by every program that knows the
# robot; the simulator's settings are one of its headers (simulator_parameters.hpp).
add_library(stance_config
  src/stand_config.cpp
  src/robot_setup.cpp
)
stance_library(stance_config config)
target_link_libraries(stance_config
  PUBLIC stance_estimator stance_contact stance_model stance_core
  PRIVATE nlohmann_json::nlohmann_json
)
