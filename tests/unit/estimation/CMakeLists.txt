softjoint_add_unit_test(NAME test_estimation SOURCES imu_sample_test.cpp)

# The Kalman filters: exact arithmetic and refusal of bad data, then behaviour on synthetic joint motion.
softjoint_add_unit_test(NAME test_estimation_filters
                        SOURCES joint_filter_exact_test.cpp joint_filter_motion_test.cpp synthetic_joint.cpp)
