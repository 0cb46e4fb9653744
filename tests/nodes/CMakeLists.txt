# The stages' libraries on the bus (components/nodes), over real DDS in one
# process: each binary its own domain (86, 87).
stance_add_test(stance_actuation_node_test SOURCES actuation_node_test.cpp
  LIBS stance_actuation_node stance_test_shm SERIAL)
stance_add_test(stance_estimator_node_test SOURCES estimator_node_test.cpp
  LIBS stance_estimator_node stance_test_shm SERIAL)
