# Benchmarks (host builds only; run them from host-release). Google Benchmark targets plus the report program
# that ./softjoint bench mpc turns into build/bench/mpc.json.
find_package(benchmark REQUIRED)

add_executable(mpc_benchmark mpc_benchmark.cpp)
target_include_directories(mpc_benchmark PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/mpc)
target_link_libraries(mpc_benchmark PRIVATE softjoint_core benchmark::benchmark)
softjoint_project_warnings(mpc_benchmark)

add_executable(mpc_report mpc_report.cpp)
target_include_directories(mpc_report PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/mpc)
target_link_libraries(mpc_report PRIVATE softjoint_core)
softjoint_project_warnings(mpc_report)
