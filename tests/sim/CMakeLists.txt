stance_add_test(simulator_test SOURCES simulator_test.cpp LIBS stance_sim stance_test_robots)
# The stand monitor stance-stand's loop and stance-sim share.
stance_add_test(stand_monitor_test SOURCES stand_monitor_test.cpp LIBS stance_sim)
