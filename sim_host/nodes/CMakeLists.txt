# The CAN nodes of issue 5: the plant on the bus and the controller (firmware/app's JointApp on linux_port) as two
# processes on SocketCAN (vcan0 system bus, vcan1 plant I/O bus). Host only.
# The controller node runs the boards' application (softjoint_fw_app: JointApp, its mailbox and rings, the
# parameter record) on linux_port.hpp's BoardPort.
add_library(softjoint_nodes STATIC operator_frames.cpp controller_trace.cpp bus_endpoint.cpp latency_histogram.cpp
                                   table1_summary.cpp exact_log.cpp run_log_file.cpp slcan_link.cpp linux_port.cpp)
target_include_directories(softjoint_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(softjoint_nodes PUBLIC softjoint_experiments softjoint_closed_loop softjoint_hal_linux
                                             softjoint_metrics softjoint_fw_app)
softjoint_project_warnings(softjoint_nodes)

add_executable(softjoint_plant_node plant_node_main.cpp)
target_link_libraries(softjoint_plant_node PRIVATE softjoint_nodes)
softjoint_project_warnings(softjoint_plant_node)

add_executable(softjoint_controller_node controller_node_main.cpp)
target_link_libraries(softjoint_controller_node PRIVATE softjoint_nodes)
softjoint_project_warnings(softjoint_controller_node)

# A bus run's outputs from the plant node's raw log and the controller's trace, natively (the demo).
add_executable(softjoint_bus_finish bus_finish_main.cpp)
target_link_libraries(softjoint_bus_finish PRIVATE softjoint_nodes)
softjoint_project_warnings(softjoint_bus_finish)

# Compares a bus run's merged log with the in-process run of the same (wire-quantized) scenario.
add_executable(softjoint_bus_compare bus_compare_main.cpp)
target_link_libraries(softjoint_bus_compare PRIVATE softjoint_nodes)
softjoint_project_warnings(softjoint_bus_compare)

# The processor-in-the-loop reference: the in-process run with the firmware's split MPC schedule (or the combined
# one), as table1 summary JSON (tests/pil).
add_executable(softjoint_pil_reference slcan_pil_reference_main.cpp)
target_link_libraries(softjoint_pil_reference PRIVATE softjoint_nodes)
softjoint_project_warnings(softjoint_pil_reference)
