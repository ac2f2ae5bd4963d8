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

# The drivers' arithmetic and encodings (bit timing, DAC mapping, ADC scaling, IMU conversion, IWDG, timers):
# no registers, also compiled for the host by tests/unit/stm32f405_drivers.
add_library(softjoint_stm32f405_portable STATIC
  portable/can_bit_timing.cpp portable/valve_dac_map.cpp portable/pressure_scale.cpp
  portable/icm42688_convert.cpp portable/iwdg_config.cpp portable/timer_division.cpp)
target_include_directories(softjoint_stm32f405_portable PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/portable
                           ${PROJECT_SOURCE_DIR}/hal/include)
target_link_libraries(softjoint_stm32f405_portable PUBLIC softjoint_core)
softjoint_project_warnings(softjoint_stm32f405_portable)

# The register-level drivers. A static library: an image links only the drivers it uses (and with them their
# interrupt handlers, which replace the weak defaults of the vector table).
add_library(softjoint_stm32f405_drivers STATIC
  gpio.cpp timers.cpp bxcan.cpp valve_dac.cpp pressure_adc.cpp imu_spi.cpp watchdog.cpp param_flash.cpp)
target_include_directories(softjoint_stm32f405_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# param_flash.cpp stores firmware/app's parameter record.
target_link_libraries(softjoint_stm32f405_drivers PUBLIC softjoint_stm32f405_portable softjoint_fw_app softjoint_fw_common)
softjoint_project_warnings(softjoint_stm32f405_drivers)

# The product image: JointApp (firmware/app) on this board's port; ./softjoint flash writes it.
softjoint_add_firmware_image(NAME softjoint_stm32f405 BOARD stm32f405
  SOURCES app_main.cpp stm32_port.cpp
  LIBS softjoint_fw_app softjoint_stm32f405_drivers softjoint_core)
# An image larger than a memory region fails the link. check_fit.cmake reports flash, SRAM and CCM against the
# chip and against the issue's budget (images/softjoint_stm32f405.fit.json, which the flash verb also checks).
add_custom_target(softjoint_stm32f405_fit ALL
  COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:softjoint_stm32f405> -DSIZE=${CMAKE_SIZE}
          -DJSON=${CMAKE_BINARY_DIR}/images/softjoint_stm32f405.fit.json -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fit.cmake
  DEPENDS softjoint_stm32f405
  COMMENT "Does softjoint_stm32f405 fit the STM32F405?"
  VERBATIM)

# Emulator test image (never flashed): the drivers on QEMU netduinoplus2 with the hardware absent; run and checked
# by tests/stm32f405_board.
softjoint_add_firmware_image(NAME fw_stm32f405_absent_hw BOARD stm32f405_qemu
  SOURCES absent_hw_check.cpp LIBS softjoint_stm32f405_drivers softjoint_fw_app softjoint_core)
