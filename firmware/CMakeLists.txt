# Bare-metal images. Boards live in firmware/boards/<board>/.
file(GLOB SOFTJOINT_BOARD_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/boards/*/CMakeLists.txt)
foreach(board_cmake ${SOFTJOINT_BOARD_DIRS})
  get_filename_component(board_dir ${board_cmake} DIRECTORY)
  add_subdirectory(${board_dir})
endforeach()
