# Command-line programs over the libraries.
add_executable(stance-solve stance_solve.cpp)
target_link_libraries(stance-solve PRIVATE stance_lcp_text stance_contact_json CLI11::CLI11)
install(TARGETS stance-solve RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(STANCE_WITH_REFERENCE)
  if(STANCE_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
  endif()
  # One run of the paper's standing experiment with the solvers asked for
  # (deploy/reproduce-paper, docs/paper/).
  add_executable(stance-paper stance_paper.cpp)
  target_link_libraries(stance-paper PRIVATE stance_stand stance_reference stance_contact_json CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

if(NOT STANCE_WITH_DDS)
  return()
endif()

# The cost of one DDS hop with stance's topics and QoS (docs/benchmarks.md).
add_executable(stance-bus-bench bus_bench.cpp)
target_link_libraries(stance-bus-bench PRIVATE stance_bus CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)

# Observe, record and replay the bus from another process (docs/observe.md).
add_executable(stance-spy stance_spy.cpp)
target_link_libraries(stance-spy PRIVATE stance_bus CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)

# Drive a running set: velocity commands on stance/motion_command (docs/launch.md).
add_executable(stance-drive stance_drive.cpp)
target_link_libraries(stance-drive PRIVATE stance_bus CLI11::CLI11)
install(TARGETS stance-spy stance-drive RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Fault injection: hostile samples on a control topic of a running set
# (tests/integration/hostile_*.sh, docs/observe.md).
add_executable(stance-inject stance_inject.cpp)
target_link_libraries(stance-inject PRIVATE stance_bus CLI11::CLI11)

# Tries to drive a set's motors from outside it: the security tests' intruder (docs/security.md).
add_executable(stance-intruder stance_intruder.cpp)
target_link_libraries(stance-intruder PRIVATE stance_bus CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
