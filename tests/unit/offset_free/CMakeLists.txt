# Offset-free control (issue 10): the controller against a linear plant whose parameters differ from its model.
softjoint_add_unit_test(NAME test_offset_free SOURCES offset_free_test.cpp)
target_include_directories(test_offset_free PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/joint)
