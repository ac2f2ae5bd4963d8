# stm32f405: the valve controller board (Cortex-M4F at 168 MHz, 1 MiB flash, 128 KiB SRAM + 64 KiB CCM).
# Images: softjoint_add_firmware_image(NAME .. BOARD stm32f405 SOURCES ..), see cmake/SoftjointFirmware.cmake.
add_library(softjoint_board_stm32f405 OBJECT startup.cpp clock.cpp instruction_counter.cpp)
target_include_directories(softjoint_board_stm32f405 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(softjoint_board_stm32f405 PUBLIC softjoint_fw_common)
target_link_options(softjoint_board_stm32f405 INTERFACE -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
set_target_properties(softjoint_board_stm32f405 PROPERTIES
  SOFTJOINT_LINKER_SCRIPTS "${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld;${PROJECT_SOURCE_DIR}/firmware/common/softjoint_cortex_m_sections.ld")
softjoint_project_warnings(softjoint_board_stm32f405)
