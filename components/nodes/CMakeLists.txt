# One program per controller stage: a thin DDS node over the stage's library.
# The simulator's node lives in simulator/ (stance-sim).
add_executable(stance-estimator src/estimator_main.cpp)
target_link_libraries(stance-estimator PRIVATE stance_bus stance_estimator stance_stand)

add_executable(stance-phase1 src/phase1_main.cpp)
target_link_libraries(stance-phase1 PRIVATE stance_bus stance_contact stance_reference)

add_executable(stance-phase2 src/phase2_main.cpp)
target_link_libraries(stance-phase2 PRIVATE stance_bus stance_contact)

add_executable(stance-actuation src/actuation_main.cpp)
target_link_libraries(stance-actuation PRIVATE stance_bus stance_actuation stance_stand Threads::Threads)
