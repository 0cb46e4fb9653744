# stance_stand: the in-process closed loop (estimator, Phase I and II,
# actuation's choice and the simulator in one process) and stance-stand.
add_library(stance_stand src/stand_loop.cpp)
stance_library(stance_stand stand)
target_link_libraries(stance_stand
  PUBLIC stance_config stance_sim stance_estimator stance_contact stance_model stance_core
  PRIVATE nlohmann_json::nlohmann_json
)

add_executable(stance-stand src/stance_stand_main.cpp)
target_link_libraries(stance-stand PRIVATE stance_stand CLI11::CLI11)
install(TARGETS stance-stand RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
