# stm32f405: the valve controller board (Cortex-M4F at 168 MHz, 1 MiB flash, 128 KiB SRAM + 64 KiB CCM).
# Images: softjoint_add_firmware_image(NAME .. BOARD stm32f405 SOURCES ..), see cmake/SoftjointFirmware.cmake.
# BOARD stm32f405_qemu is the same code linked for QEMU's netduinoplus2 (no CCM there): emulator tests only.
foreach(variant stm32f405 stm32f405_qemu)
  add_library(softjoint_board_${variant} OBJECT startup.cpp clock.cpp instruction_counter.cpp)
  target_include_directories(softjoint_board_${variant} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(softjoint_board_${variant} PUBLIC softjoint_fw_common)
  target_link_options(softjoint_board_${variant} INTERFACE -L${CMAKE_CURRENT_SOURCE_DIR}
                      -T${CMAKE_CURRENT_SOURCE_DIR}/${variant}.ld)
  set_target_properties(softjoint_board_${variant} PROPERTIES
    SOFTJOINT_LINKER_SCRIPTS "${CMAKE_CURRENT_SOURCE_DIR}/${variant}.ld;${CMAKE_CURRENT_SOURCE_DIR}/stm32f405_memory.ld;${PROJECT_SOURCE_DIR}/firmware/common/softjoint_cortex_m_sections.ld")
  softjoint_project_warnings(softjoint_board_${variant})
endforeach()
