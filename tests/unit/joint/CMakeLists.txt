softjoint_add_unit_test(NAME test_joint SOURCES joint_state_machine_test.cpp safety_supervisor_test.cpp joint_controller_test.cpp
                        plant_monitor_test.cpp joint_controller_regression_test.cpp
                        tick_clock_test.cpp latency_compensation_test.cpp)
