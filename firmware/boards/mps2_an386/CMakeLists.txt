# mps2_an386: the Cortex-M4F board QEMU emulates (-machine mps2-an386). Images for it are made with
# softjoint_add_firmware_image(NAME .. BOARD mps2_an386 SOURCES ..), see cmake/SoftjointFirmware.cmake.
add_library(softjoint_board_mps2_an386 OBJECT startup.cpp instruction_counter.cpp)
target_include_directories(softjoint_board_mps2_an386 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(softjoint_board_mps2_an386 PUBLIC softjoint_fw_common)
target_link_options(softjoint_board_mps2_an386 INTERFACE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
set_target_properties(softjoint_board_mps2_an386 PROPERTIES
  SOFTJOINT_LINKER_SCRIPTS "${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld;${PROJECT_SOURCE_DIR}/firmware/common/softjoint_cortex_m_sections.ld")
softjoint_project_warnings(softjoint_board_mps2_an386)

# The board's side of the inner tick (the SLCAN link and the UART) runs every tick: for speed, like core's.
set_source_files_properties(mps2_port.cpp slcan_link.cpp PROPERTIES COMPILE_OPTIONS -O2)
# The joint's firmware for QEMU (JointApp on an SLCAN link, SysTick inner tick, PendSV MPC); see app_main.cpp.
softjoint_add_firmware_image(NAME softjoint_mps2_an386 BOARD mps2_an386
  SOURCES app_main.cpp mps2_port.cpp slcan_link.cpp cmsdk_watchdog.cpp
  LIBS softjoint_fw_app softjoint_core softjoint_fw_common
  STACK_BYTES 131072)  # JointController::configure needs more than the board's default 32 KiB (measured: see README)
