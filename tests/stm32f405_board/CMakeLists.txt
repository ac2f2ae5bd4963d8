# The stm32f405 drivers in QEMU netduinoplus2 with the hardware absent (host build; the image comes from the
# firmware preset, firmware/boards/stm32f405/absent_hw_check.cpp). Each status is the one the driver must give
# when its part is missing: the IMU answers 0x00 (kNoDevice = 2), bxCAN never acknowledges initialisation
# (kNoDevice = 4, then send kNotOpen = 3), the ADC's DMA never runs (not fresh), and the parameter store's
# SRAM-resident erase runs and returns, after which QEMU's read-only flash fails the read-back (kVerifyFailed = 5).
# The watchdog reload for fw::app::kWatchdogTimeout_us (50 ms) at 32 kHz / 4 is 399.
set(image ${SOFTJOINT_FIRMWARE_BINARY_DIR}/images/fw_stm32f405_absent_hw.elf)
set(expected "(?s)clock_advances 1\n.*valves_status 0\n.*valve0_code_after_open 0\n.*pressure_status 0\n")
string(APPEND expected ".*pressure_fresh_without_dma 0\n.*imu_status 2\n.*imu_fresh 0\n.*can_status 4\n")
string(APPEND expected ".*can_send_status 3\n.*watchdog_status 0\n.*watchdog_reload 399\n")
string(APPEND expected ".*param_load_record_status [12]\n.*param_save_status 5\n.*absent_hw_check done")
add_test(NAME firmware_stm32f405_drivers_absent_hw
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/qemu/run_image.py ${image} --machine netduinoplus2
                 --timeout 60 --expect-regex "${expected}")
set_tests_properties(firmware_stm32f405_drivers_absent_hw PROPERTIES LABELS firmware TIMEOUT 120)

# The fit check (firmware/boards/stm32f405/check_fit.cmake) against the size report and against made-up tables.
find_program(SOFTJOINT_ARM_SIZE arm-none-eabi-size REQUIRED)
add_test(NAME firmware_stm32f405_fit_check
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_fit_test.py
                 ${PROJECT_SOURCE_DIR}/firmware/boards/stm32f405/check_fit.cmake ${SOFTJOINT_FIRMWARE_BINARY_DIR}/images
                 ${SOFTJOINT_ARM_SIZE})
set_tests_properties(firmware_stm32f405_fit_check PROPERTIES LABELS firmware TIMEOUT 60)
