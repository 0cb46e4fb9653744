# The stages' libraries on the bus (components/nodes), over real DDS in one
# process: each binary its own domain (86, 87, 88).
stance_add_test(stance_actuation_node_test SOURCES actuation_node_test.cpp
  LIBS stance_actuation_node stance_test_shm SERIAL)
stance_add_test(stance_estimator_node_test SOURCES estimator_node_test.cpp
  LIBS stance_estimator_node stance_test_shm SERIAL)
stance_add_test(stance_contact_nodes_test SOURCES contact_nodes_test.cpp
  LIBS stance_phase1_node stance_phase2_node stance_test_contact stance_test_shm SERIAL)
