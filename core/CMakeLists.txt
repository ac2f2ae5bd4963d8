# The fixed-memory controller. Pure C++: no OS, HAL or vendor headers, no heap, no clock.
# Every module adds its sources under core/src/<module>/ and its headers under core/include/softjoint/<module>/.
file(GLOB_RECURSE SOFTJOINT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(softjoint_core STATIC ${SOFTJOINT_CORE_SOURCES})
target_include_directories(softjoint_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softjoint_core PUBLIC softjoint_eigen)
# Eigen must never reach for the heap in core; on the host the tests also arm Eigen's run-time check.
target_compile_definitions(softjoint_core PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=16384)
softjoint_project_warnings(softjoint_core)
# The firmware is built for size (-Os), but at -Os Eigen's small fixed-size products stay out-of-line calls and
# the MPC solve costs about 3x the instructions of -O2 (measured with callgrind on the closed-loop scenario). The
# file that instantiates the solver for the firmware (the only one: mpc_solver.hpp declares it extern) is compiled
# for speed.
if(CMAKE_CROSSCOMPILING)
  # The parameter table without its names and units on the boards (parameter_table.cpp says why).
  set_source_files_properties(src/joint/parameter_table.cpp PROPERTIES COMPILE_DEFINITIONS SOFTJOINT_PARAMETER_TEXT=0)
  set_source_files_properties(src/control/mpc/mpc_solver_float20.cpp PROPERTIES COMPILE_OPTIONS -O2)
  # The inner tick (tick_inner) and the 2-state baseline MPC live here; kept at -O2 for the tick's budget, and
  # so are the parts of the 1 kHz path that live elsewhere: the joint filter's step, the PID loops and the
  # supervisor (at -Os the filter's 7 x 7 loops stay rolled calls into its helpers, and std::isfinite a library
  # call). The plant monitor is built for size: at -O2 it is 500 B more of a flash budget with 400 B left, and the
  # tick has the instructions to spare (steps_short PIL worst tick 8 880 with it at -Os).
  set_source_files_properties(src/joint/joint_controller.cpp src/estimation/joint_filter.cpp src/control/pid.cpp
                              src/joint/safety_supervisor.cpp src/joint/tick_clock.cpp src/joint/joint_node.cpp src/protocol/messages.cpp
                              src/protocol/slcan.cpp src/protocol/message_fields.cpp src/estimation/filter_common.cpp
                              src/estimation/model_coupling.cpp src/joint/joint_state_machine.cpp
                              PROPERTIES COMPILE_OPTIONS -O2)
endif()
