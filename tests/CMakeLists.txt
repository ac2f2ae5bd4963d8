# Every test directory with a CMakeLists.txt registers its own tests:
#   unit/<module>/    core unit tests (GoogleTest)
#   functional/       closed loop in one process
#   integration/      processes over SocketCAN
#   firmware/         the ARM images in QEMU
file(GLOB SOFTJOINT_TEST_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt
     ${CMAKE_CURRENT_SOURCE_DIR}/unit/*/CMakeLists.txt)
foreach(test_cmake ${SOFTJOINT_TEST_DIRS})
  get_filename_component(test_dir ${test_cmake} DIRECTORY)
  add_subdirectory(${test_dir})
endforeach()
