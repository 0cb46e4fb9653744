# stance_actuation: which torques to send for a tick (pure; the node times it).
add_library(stance_actuation src/actuation.cpp)
target_include_directories(stance_actuation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_actuation PUBLIC stance_contact stance_core)
