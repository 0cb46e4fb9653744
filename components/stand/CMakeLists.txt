# stance_stand: the in-process closed loop (issue 3, item 5) and stance-stand.
add_library(stance_stand
  src/stand_config.cpp
  src/stand_loop.cpp
  src/stand_monitor.cpp
  src/robot_setup.cpp
)
target_include_directories(stance_stand PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_stand
  PUBLIC stance_estimator stance_sim stance_contact stance_model stance_core
  PRIVATE nlohmann_json::nlohmann_json
)
target_compile_definitions(stance_stand PRIVATE
  STANCE_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/deploy/robots/quadruped.json")

add_executable(stance-stand src/stance_stand_main.cpp)
target_link_libraries(stance-stand PRIVATE stance_stand CLI11::CLI11)
