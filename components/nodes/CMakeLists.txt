# One program per controller stage: a thin DDS node over the stage's library.
# The simulator's node lives in simulator/ (stance-sim). Phase I and II know
# no robot: they link the bus and the contact library only.

# The stages' libraries on the bus (component nodes), under the mains.
# stance_actuation_node: the actuation stage's timing on the bus (which
# command goes out when), tested in-process over DDS (tests/nodes).
add_library(stance_actuation_node src/actuation_node.cpp)
stance_library(stance_actuation_node nodes)
target_link_libraries(stance_actuation_node PUBLIC stance_bus stance_actuation Threads::Threads)

# stance_phase1_node, stance_phase2_node: the contact solve's stages on the
# bus (no robot: the bus and the contact library only).
add_library(stance_phase1_node src/phase1_node.cpp)
stance_library(stance_phase1_node nodes)
target_link_libraries(stance_phase1_node PUBLIC stance_bus stance_contact)
add_library(stance_phase2_node src/phase2_node.cpp)
stance_library(stance_phase2_node nodes)
target_link_libraries(stance_phase2_node PUBLIC stance_bus stance_contact)

# stance_estimator_node: the estimator stage's tick on the bus (state in,
# contact problem out, the motion commands), tested in-process (tests/nodes).
add_library(stance_estimator_node src/estimator_node.cpp)
stance_library(stance_estimator_node nodes)
target_link_libraries(stance_estimator_node PUBLIC stance_bus stance_config stance_estimator)

add_executable(stance-estimator src/estimator_main.cpp)
target_link_libraries(stance-estimator PRIVATE stance_estimator_node)

add_executable(stance-phase1 src/phase1_main.cpp)
target_link_libraries(stance-phase1 PRIVATE stance_phase1_node)
if(STANCE_WITH_REFERENCE)
  # --solver ipopt (the paper's Phase I by an interior-point method).
  target_link_libraries(stance-phase1 PRIVATE stance_reference)
  target_compile_definitions(stance-phase1 PRIVATE STANCE_WITH_REFERENCE=1)
endif()

add_executable(stance-phase2 src/phase2_main.cpp)
target_link_libraries(stance-phase2 PRIVATE stance_phase2_node)

add_executable(stance-actuation src/actuation_main.cpp)
target_link_libraries(stance-actuation PRIVATE stance_actuation_node stance_config)

# stance-controller: the controller stages composed in one process.
add_executable(stance-controller src/controller_main.cpp)
target_link_libraries(stance-controller PRIVATE stance_estimator_node stance_phase1_node
  stance_phase2_node stance_actuation_node stance_config)

install(TARGETS stance-estimator stance-phase1 stance-phase2 stance-actuation stance-controller
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
