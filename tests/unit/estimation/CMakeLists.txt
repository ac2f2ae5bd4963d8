softjoint_add_unit_test(NAME test_estimation SOURCES imu_sample_test.cpp sin_cos_test.cpp)

# The Kalman filters: exact arithmetic and refusal of bad data, behaviour on synthetic joint motion, and
# consistency (NEES) over Monte Carlo runs, and the disturbance state at rest. About 3 s under the sanitizers.
softjoint_add_unit_test(NAME test_estimation_filters
                        SOURCES joint_filter_exact_test.cpp joint_filter_motion_test.cpp tilt_filter_test.cpp gate_lockout_test.cpp
                                model_coupling_test.cpp nees_test.cpp joint_filter_disturbance_test.cpp synthetic_joint.cpp)
