# stance-sim (issue 4): the simulator node's loop on a real bus against a
# test-side fake actuation, and the program's exit codes.
stance_add_test(sim_node_test SOURCES sim_node_test.cpp
  LIBS stance_sim_node stance_estimator stance_contact stance_allocation_counter
       nlohmann_json::nlohmann_json Threads::Threads stance_test_shm SERIAL)
stance_add_test(stance_sim_main_test SOURCES stance_sim_main_test.cpp
  LIBS stance_sim_node Threads::Threads stance_test_shm stance_test_programs)
add_dependencies(stance_sim_main_test stance-sim)
target_compile_definitions(stance_sim_main_test PRIVATE STANCE_SIM_BINARY="$<TARGET_FILE:stance-sim>")
