# Bare-metal images. Boards live in firmware/boards/<board>/; board-independent support in firmware/common/.
include(SoftjointFirmware)
add_subdirectory(common)
# The board-independent application (JointApp, BoardPort) every board's image runs.
add_subdirectory(app)
file(GLOB SOFTJOINT_BOARD_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/boards/*/CMakeLists.txt)
foreach(board_cmake ${SOFTJOINT_BOARD_DIRS})
  get_filename_component(board_dir ${board_cmake} DIRECTORY)
  add_subdirectory(${board_dir})
endforeach()
# Test images (the fixed-memory self-check and friends); the host build's tests/firmware runs them in QEMU.
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/firmware/images ${CMAKE_BINARY_DIR}/tests/firmware/images)
# Firmware benchmark images (e.g. instructions per MPC solve), if a helper has added them.
if(EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/firmware/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/benchmarks/firmware ${CMAKE_BINARY_DIR}/benchmarks/firmware)
endif()
