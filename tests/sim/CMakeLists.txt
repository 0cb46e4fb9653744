stance_add_test(simulator_test SOURCES simulator_test.cpp LIBS stance_sim)
target_compile_definitions(simulator_test PRIVATE STANCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
