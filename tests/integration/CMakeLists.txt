# Integration tests: processes over SocketCAN. Each runs through `./softjoint vcan --`, which boots a VM where the
# running kernel has no vcan (under TCG that takes seconds, hence few tests that each group several checks, and
# generous timeouts).
set(SOFTJOINT_VCAN_RUNNER ${CMAKE_SOURCE_DIR}/softjoint)

# The runner itself: exit code, stdout, stderr, arguments, cwd and environment pass through.
add_test(NAME integration.vcan_runner
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan_runner_test.sh ${SOFTJOINT_VCAN_RUNNER})
set_tests_properties(integration.vcan_runner PROPERTIES LABELS integration TIMEOUT 300)

# SocketCanBus on vcan (GoogleTest, one process, so one boot) and can-utils, in the same VM.
add_executable(socketcan_bus_integration_test socketcan_bus_test.cpp)
target_link_libraries(socketcan_bus_integration_test PRIVATE softjoint_hal_linux GTest::gtest_main)
softjoint_project_warnings(socketcan_bus_integration_test)
add_test(NAME integration.socketcan
         COMMAND ${SOFTJOINT_VCAN_RUNNER} vcan --timeout 240 --
                 ${CMAKE_CURRENT_SOURCE_DIR}/socketcan_checks.sh $<TARGET_FILE:socketcan_bus_integration_test>)
set_tests_properties(integration.socketcan PROPERTIES LABELS integration TIMEOUT 300)
# One VM at a time (each wants both cores): see nodes/CMakeLists.txt.
set_tests_properties(integration.vcan_runner integration.socketcan PROPERTIES RESOURCE_LOCK softjoint_vcan_vm)

# The CAN nodes over the bus: the demo path, can-utils, the supervisor's paths.
add_subdirectory(nodes)
