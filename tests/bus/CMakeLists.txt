stance_add_test(stance_bus_convert_test SOURCES convert_test.cpp latency_window_test.cpp recording_test.cpp
  stamps_test.cpp motion_command_inbox_test.cpp owner_arbiter_test.cpp tick_join_test.cpp
  stage_input_test.cpp
  LIBS stance_bus stance_test_contact stance_allocation_counter)
stance_add_test(stance_bus_dds_test SOURCES bus_test.cpp LIBS stance_bus stance_test_shm SERIAL)
# The failover QoS in a process of its own: Fast DDS profiles are process-wide.
# Timing-sensitive (a 1 ms writer against a 3.5 ms deadline on a loaded 2-core
# host): label retry.
stance_add_test(stance_bus_failover_test SOURCES bus_failover_test.cpp LIBS stance_bus stance_test_shm SERIAL RETRY)
# The failover QoS (SHARED ownership) with a stage input's OwnerArbiter: its
# own process, for the same reason.
stance_add_test(stance_bus_arbiter_dds_test SOURCES owner_arbiter_dds_test.cpp LIBS stance_bus stance_test_shm SERIAL)
