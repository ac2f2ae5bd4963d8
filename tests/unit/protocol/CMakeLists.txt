softjoint_add_unit_test(NAME test_protocol
  SOURCES codec_test.cpp codec_fuzz_test.cpp dispatch_test.cpp fields_test.cpp parameter_table_test.cpp packing_test.cpp
          joint_consistency_test.cpp)
