softjoint_add_unit_test(NAME test_slcan SOURCES slcan_test.cpp)
