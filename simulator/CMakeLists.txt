# The Simbody simulator library (issue 3) and, later, its process (issue 4).
add_library(stance_sim src/simulator.cpp)
target_include_directories(stance_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_sim PUBLIC stance_model stance_core)
