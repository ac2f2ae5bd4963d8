softjoint_add_unit_test(NAME test_mpc SOURCES mpc_solver_test.cpp mpc_accuracy_test.cpp mpc_float32_instances_test.cpp)
target_include_directories(test_mpc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The exact reference (dense interior point, 500 instances) is too slow unoptimized; the sanitizers stay on.
target_compile_options(test_mpc PRIVATE -O2)
