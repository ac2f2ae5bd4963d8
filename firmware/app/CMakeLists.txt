# The board-independent firmware application (JointApp on a BoardPort). Every board's image links it; on the host
# the same library runs in the Linux controller node (sim_host/nodes) and the unit tests (tests/unit/fw_app).
add_library(softjoint_fw_app STATIC src/joint_app.cpp src/work_stats.cpp src/param_record.cpp)
target_include_directories(softjoint_fw_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softjoint_fw_app PUBLIC softjoint_core)
softjoint_project_warnings(softjoint_fw_app)
# The inner tick's frame handling (drain, decode, send) is part of the 1 kHz path: for speed, like core's.
if(CMAKE_CROSSCOMPILING)
  set_source_files_properties(src/joint_app.cpp PROPERTIES COMPILE_OPTIONS -O2)
endif()
# The configuration compiled in is ControllerConfig{}: the defaults of core's parameter table. Nothing here reads
# sim_host/ or runs a generator.
