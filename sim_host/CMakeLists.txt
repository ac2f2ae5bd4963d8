# Host-only simulator code. Each subdirectory with a CMakeLists.txt (metrics, plant, nodes, experiments, ...)
# registers its own targets, so helpers can add theirs without editing this file.
file(GLOB SOFTJOINT_SIM_HOST_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT SOFTJOINT_SIM_HOST_DIRS)
foreach(sim_cmake ${SOFTJOINT_SIM_HOST_DIRS})
  get_filename_component(sim_dir ${sim_cmake} DIRECTORY)
  add_subdirectory(${sim_dir})
endforeach()
