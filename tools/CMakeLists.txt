# Host tools. Each subdirectory with a CMakeLists.txt (sysid, ...) registers its own targets, so helpers can
# add theirs without editing this file.
file(GLOB SOFTJOINT_TOOL_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT SOFTJOINT_TOOL_DIRS)
foreach(tool_cmake ${SOFTJOINT_TOOL_DIRS})
  get_filename_component(tool_dir ${tool_cmake} DIRECTORY)
  add_subdirectory(${tool_dir})
endforeach()
