# The firmware images in QEMU (host build). The images themselves are built by the firmware preset into
# ${SOFTJOINT_FIRMWARE_BINARY_DIR}/images (see tests/firmware/images/CMakeLists.txt); ./softjoint test builds it first.
#
#   firmware_no_heap.<image>            link check: no malloc/new/throw in the image (issue 2, fixed-memory proof)
#   firmware_no_heap_catches_malloc     the same check must reject fw_bad_malloc
#   firmware_selfcheck_matches_host     fw_selfcheck in QEMU prints the host's numbers within tolerance
#   firmware_stm32f405_selfcheck_matches_host  the same on the stm32f405 image in QEMU netduinoplus2
#   firmware_selfcheck_comparator       the comparator rejects perturbed output
#   firmware_icount_counts_loops        the instruction counter against loops of known length
#   firmware_tick_bound                 JointApp's inner tick with operator frames on its heaviest ticks and bursts
#                                       of 8 a tick stays within 10 k M4F instructions (fw_tick_bound)
#   firmware_fault_reports_and_exits    a HardFault is reported and ends the run with status 131
find_program(SOFTJOINT_QEMU_ARM qemu-system-arm REQUIRED)
find_program(SOFTJOINT_ARM_NM arm-none-eabi-nm REQUIRED)
set(SOFTJOINT_PYTHON_EXE /usr/bin/python3)
set(images ${SOFTJOINT_FIRMWARE_BINARY_DIR}/images)
set(run_image ${PROJECT_SOURCE_DIR}/tools/qemu/run_image.py)

# The self-check on the host: the same source as the image, the same formatter.
add_executable(softjoint_selfcheck_host
  selfcheck/core_selfcheck.cpp
  selfcheck/host_main.cpp
  ${PROJECT_SOURCE_DIR}/firmware/common/src/printer.cpp
  ${PROJECT_SOURCE_DIR}/firmware/common/src/text_format.cpp)
target_include_directories(softjoint_selfcheck_host PRIVATE ${PROJECT_SOURCE_DIR}/firmware/common/include)
target_link_libraries(softjoint_selfcheck_host PRIVATE softjoint_core)
softjoint_project_warnings(softjoint_selfcheck_host)

# The formatter's own unit test (it is what both sides print through).
softjoint_add_unit_test(NAME test_fw_text_format
  SOURCES text_format_test.cpp ${PROJECT_SOURCE_DIR}/firmware/common/src/text_format.cpp)
target_include_directories(test_fw_text_format PRIVATE ${PROJECT_SOURCE_DIR}/firmware/common/include)

foreach(image fw_selfcheck fw_icount_check fw_fault_check fw_stm32f405_core fw_stm32f405_selfcheck
              softjoint_stm32f405)
  add_test(NAME firmware_no_heap.${image}
           COMMAND ${SOFTJOINT_PYTHON_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.py ${images}/${image}.elf
                   --nm ${SOFTJOINT_ARM_NM})
endforeach()
add_test(NAME firmware_no_heap_catches_malloc
         COMMAND ${SOFTJOINT_PYTHON_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.py ${images}/fw_bad_malloc.elf
                 --nm ${SOFTJOINT_ARM_NM} --expect-found malloc)
add_test(NAME firmware_selfcheck_matches_host
         COMMAND ${SOFTJOINT_PYTHON_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/compare_selfcheck.py
                 --host $<TARGET_FILE:softjoint_selfcheck_host> --image ${images}/fw_selfcheck.elf --timeout 120)
add_test(NAME firmware_stm32f405_selfcheck_matches_host
         COMMAND ${SOFTJOINT_PYTHON_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/compare_selfcheck.py
                 --host $<TARGET_FILE:softjoint_selfcheck_host> --image ${images}/fw_stm32f405_selfcheck.elf
                 --machine netduinoplus2 --timeout 120)
add_test(NAME firmware_selfcheck_comparator
         COMMAND ${SOFTJOINT_PYTHON_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/compare_selfcheck.py
                 --self-test $<TARGET_FILE:softjoint_selfcheck_host>)
add_test(NAME firmware_tick_bound
         COMMAND ${SOFTJOINT_PYTHON_EXE} ${run_image} ${images}/fw_tick_bound.elf --timeout 120
                 --expect-regex "tick_bound PASS")
add_test(NAME firmware_icount_counts_loops
         COMMAND ${SOFTJOINT_PYTHON_EXE} ${run_image} ${images}/fw_icount_check.elf --timeout 60
                 --expect-regex "icount_check PASS")
add_test(NAME firmware_fault_reports_and_exits
         COMMAND ${SOFTJOINT_PYTHON_EXE} ${run_image} ${images}/fw_fault_check.elf --timeout 60 --expect-status 131
                 --expect-regex "FAULT HardFault")
set_tests_properties(
  firmware_no_heap.fw_selfcheck firmware_no_heap.fw_icount_check firmware_no_heap.fw_fault_check
  firmware_no_heap.fw_stm32f405_core firmware_no_heap.fw_stm32f405_selfcheck firmware_no_heap.softjoint_stm32f405
  firmware_no_heap_catches_malloc firmware_selfcheck_matches_host firmware_stm32f405_selfcheck_matches_host firmware_selfcheck_comparator
  firmware_icount_counts_loops firmware_fault_reports_and_exits firmware_tick_bound
  PROPERTIES LABELS firmware TIMEOUT 180)
