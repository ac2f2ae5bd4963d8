# Test images for mps2_an386 (firmware build; the host build's tests/firmware/CMakeLists.txt runs and checks them).
#   fw_selfcheck      the whole core, every algorithm once (issue 2, the fixed-memory proof)
#   fw_bad_malloc     calls malloc on purpose: proves the heap check catches a heap
#   fw_icount_check   loops of known instruction count against the instruction counter
#   fw_fault_check    executes an undefined instruction: proves faults end the run with a nonzero status
#   fw_stm32f405_core the whole core on the stm32f405 board (size, heap check)
#   fw_tick_bound     JointApp's inner tick with operator frames on its heaviest ticks, and bursts, within 10 k
#                     instructions (tick_bound.cpp)
#   fw_stm32f405_selfcheck  the self-check on the stm32f405 code, linked for QEMU netduinoplus2 (no CCM there)
set(selfcheck_dir ${CMAKE_CURRENT_SOURCE_DIR}/../selfcheck)
softjoint_add_firmware_image(NAME fw_selfcheck BOARD mps2_an386
  SOURCES ${selfcheck_dir}/core_selfcheck.cpp ${selfcheck_dir}/firmware_main.cpp
  LIBS softjoint_core)
softjoint_add_firmware_image(NAME fw_bad_malloc BOARD mps2_an386 SOURCES bad_malloc.cpp)
softjoint_add_firmware_image(NAME fw_icount_check BOARD mps2_an386 SOURCES icount_check.cpp)
softjoint_add_firmware_image(NAME fw_fault_check BOARD mps2_an386 SOURCES fault_check.cpp)

# The real board: the whole core in the stm32f405 image (size report and heap link check; no emulator run).
softjoint_add_firmware_image(NAME fw_stm32f405_core BOARD stm32f405
  SOURCES ${selfcheck_dir}/core_selfcheck.cpp stm32f405_core_main.cpp
  LIBS softjoint_core)
softjoint_add_firmware_image(NAME fw_stm32f405_selfcheck BOARD stm32f405_qemu
  SOURCES ${selfcheck_dir}/core_selfcheck.cpp stm32f405_qemu_main.cpp
  LIBS softjoint_core)
# Benchmark (not a test): instructions per call of the core's per-tick pieces; see core_icount.cpp.
softjoint_add_firmware_image(NAME fw_core_icount BOARD mps2_an386 SOURCES core_icount.cpp LIBS softjoint_core)
softjoint_add_firmware_image(NAME fw_tick_bound BOARD mps2_an386 SOURCES tick_bound.cpp LIBS softjoint_fw_app)
