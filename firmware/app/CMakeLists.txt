# The board-independent firmware application (JointApp on a BoardPort). Every board's image links it; the host
# unit tests (tests/unit/fw_app) compile the same sources against a fake port.
add_library(softjoint_fw_app STATIC src/joint_app.cpp src/work_stats.cpp src/param_record.cpp)
target_include_directories(softjoint_fw_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softjoint_fw_app PUBLIC softjoint_core)
softjoint_project_warnings(softjoint_fw_app)
# The inner tick's frame handling (drain, decode, send) is part of the 1 kHz path: for speed, like core's.
if(CMAKE_CROSSCOMPILING)
  set_source_files_properties(src/joint_app.cpp PROPERTIES COMPILE_OPTIONS -O2)
endif()

# The configuration compiled in: the host controller node's default parameter file, converted through the host
# loader's key table (gen_default_config.py), regenerated when either changes.
set(SOFTJOINT_FW_CONFIG_INI ${PROJECT_SOURCE_DIR}/sim_host/params/controller_tuned.ini)
set(SOFTJOINT_FW_CONFIG_TABLE ${PROJECT_SOURCE_DIR}/sim_host/closed_loop/controller_config_file.cpp)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/default_controller_config.cpp)
add_custom_command(OUTPUT ${generated}
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/gen_default_config.py --ini ${SOFTJOINT_FW_CONFIG_INI}
          --table ${SOFTJOINT_FW_CONFIG_TABLE} --out ${generated}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_default_config.py ${SOFTJOINT_FW_CONFIG_INI} ${SOFTJOINT_FW_CONFIG_TABLE}
  COMMENT "Generating the firmware's default controller configuration"
  VERBATIM)
target_sources(softjoint_fw_app PRIVATE ${generated})
