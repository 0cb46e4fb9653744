# stance_sim: the Simbody simulator library and the stand monitor that judges a
# run (shared by stance-stand's loop and stance-sim).
add_library(stance_sim src/simulator.cpp src/stand_monitor.cpp)
stance_library(stance_sim sim)
target_link_libraries(stance_sim PUBLIC stance_config stance_model stance_core)

if(NOT STANCE_WITH_DDS)
  return()
endif()

# stance_sim_node: the simulator process's loop on the bus (lockstep and
# realtime timing, measurements, telemetry, summary); stance-sim is its main.
add_library(stance_sim_node src/sim_node.cpp)
target_include_directories(stance_sim_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_sim_node
  PUBLIC stance_sim stance_config stance_bus
  PRIVATE nlohmann_json::nlohmann_json)

add_executable(stance-sim src/stance_sim_main.cpp)
target_link_libraries(stance-sim PRIVATE stance_sim_node CLI11::CLI11 Threads::Threads
  nlohmann_json::nlohmann_json)
install(TARGETS stance-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
