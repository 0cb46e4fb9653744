# Synthetic contact problems (a quadruped model, tick sequences, random
# feasible problems) for the benchmark and the tests. No simulator, no I/O.
add_library(stance_synthetic
  src/quadruped.cpp
  src/generators.cpp)
target_include_directories(stance_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Only the ContactProblem struct of stance_contact is used (header).
target_link_libraries(stance_synthetic PUBLIC stance_core stance_contact)
