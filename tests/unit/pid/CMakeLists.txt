softjoint_add_unit_test(NAME test_pid SOURCES pid_test.cpp)
