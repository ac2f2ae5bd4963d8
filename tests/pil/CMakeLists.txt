# Processor in the loop (issue 6): the mps2_an386 firmware image (built by the firmware preset into
# ${SOFTJOINT_FIRMWARE_BINARY_DIR}/images) in qemu-system-arm against host programs.
#   pil.python_can_slcan     python-can's slcan interface talks to the emulated board (version, heartbeat,
#                            version and parameter replies, statistics on close)
#   pil.closed_loop_short    lockstep closed loop with the plant node over SLCAN, steps_short cut to 5 s (one
#                            step; 25-40 s of wall time here, the full table1 takes ~12 min and runs in
#                            `./softjoint bench firmware`), metrics against the in-process references
#   pil.no_heap              the image links no malloc, new or exception runtime
#   pil.watchdog_fires       the inner tick hangs ("watchdog-test"): the CMSDK watchdog resets the board, which
#                            boots vented and disarmed and reports reset_cause watchdog in its first heartbeat
find_program(SOFTJOINT_QEMU_ARM qemu-system-arm REQUIRED)
find_program(SOFTJOINT_ARM_NM arm-none-eabi-nm REQUIRED)
set(pil_image ${SOFTJOINT_FIRMWARE_BINARY_DIR}/images/softjoint_mps2_an386.elf)
add_test(NAME pil.python_can_slcan
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_can_slcan_test.py ${pil_image}
                 --out ${CMAKE_CURRENT_BINARY_DIR}/python_can_qemu.log)
add_test(NAME pil.closed_loop_short
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pil_closed_loop_test.py --image ${pil_image}
                 --plant-node $<TARGET_FILE:softjoint_plant_node> --reference $<TARGET_FILE:softjoint_pil_reference>
                 --scenario steps_short --duration 5.0 --timeout 400 --out ${CMAKE_CURRENT_BINARY_DIR}/closed_loop_short)
add_test(NAME pil.no_heap
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/firmware/check_no_heap.py ${pil_image}
                 --nm ${SOFTJOINT_ARM_NM})
add_test(NAME pil.watchdog_fires
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/watchdog_test.py ${pil_image}
                 --out ${CMAKE_CURRENT_BINARY_DIR}/watchdog_qemu.log)
set_tests_properties(pil.python_can_slcan pil.closed_loop_short pil.no_heap pil.watchdog_fires
                     PROPERTIES LABELS "firmware;pil")
set_tests_properties(pil.watchdog_fires PROPERTIES TIMEOUT 120)
set_tests_properties(pil.python_can_slcan PROPERTIES TIMEOUT 120)
set_tests_properties(pil.closed_loop_short PROPERTIES TIMEOUT 450)
set_tests_properties(pil.no_heap PROPERTIES TIMEOUT 60)
