# stance_actuation: which torques to send for a tick (pure; the node times it).
add_library(stance_actuation src/actuation.cpp)
stance_library(stance_actuation actuation)
target_link_libraries(stance_actuation PUBLIC stance_contact stance_core)
