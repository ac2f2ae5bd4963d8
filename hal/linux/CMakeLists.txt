# softjoint_hal_linux: SocketCAN bus, CLOCK_MONOTONIC clock, and the in-memory loopback bus for unit tests.
add_library(softjoint_hal_linux STATIC
  src/loopback_can_bus.cpp
  src/monotonic_clock.cpp
  src/socketcan_bus.cpp
  src/socketcan_error.cpp)
target_include_directories(softjoint_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softjoint_hal_linux PUBLIC softjoint_hal)
softjoint_project_warnings(softjoint_hal_linux)

# Unit tests that need no CAN in the kernel. The tests that do (SocketCanBus on vcan) are in tests/integration.
softjoint_add_unit_test(NAME hal_linux_unit_tests
  SOURCES tests/loopback_can_bus_test.cpp tests/monotonic_clock_test.cpp tests/socketcan_error_test.cpp
          tests/can_bus_test.cpp tests/socketcan_bus_offline_test.cpp
  LIBS softjoint_hal_linux)
