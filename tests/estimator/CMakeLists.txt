stance_add_test(estimator_test SOURCES estimator_test.cpp
                LIBS stance_estimator stance_allocation_counter stance_test_robots)
stance_add_test(desired_motion_test SOURCES desired_motion_test.cpp
                LIBS stance_estimator stance_allocation_counter stance_test_robots)
stance_add_test(gait_test SOURCES gait_test.cpp LIBS stance_estimator stance_allocation_counter)
