# Firmware benchmark images (firmware preset; run by ./softjoint bench mpc in qemu-system-arm -icount shift=0).
#   fw_mpc_icount  instructions per MPC solve over the closed-loop scenario of issue 3, at the cap, and per
#                  1 kHz inner tick (joint filter + two PID loops), on the Cortex-M4F
softjoint_add_firmware_image(NAME fw_mpc_icount BOARD mps2_an386 SOURCES mpc_icount.cpp LIBS softjoint_core)
target_include_directories(fw_mpc_icount PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/mpc)
# The same optimization as the solver gets in the firmware (see core/CMakeLists.txt).
set_source_files_properties(mpc_icount.cpp PROPERTIES COMPILE_OPTIONS -O2)
