# The firmware application (firmware/app) on the host against a fake BoardPort, and its building blocks. The
# default configuration is generated here as for the images, and checked against the host loader.
set(fw_app ${PROJECT_SOURCE_DIR}/firmware/app)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/default_controller_config.cpp)
add_custom_command(OUTPUT ${generated}
  COMMAND /usr/bin/python3 ${fw_app}/gen_default_config.py --ini ${PROJECT_SOURCE_DIR}/sim_host/params/controller_tuned.ini
          --table ${PROJECT_SOURCE_DIR}/sim_host/closed_loop/controller_config_file.cpp --out ${generated}
  DEPENDS ${fw_app}/gen_default_config.py ${PROJECT_SOURCE_DIR}/sim_host/params/controller_tuned.ini
          ${PROJECT_SOURCE_DIR}/sim_host/closed_loop/controller_config_file.cpp
  VERBATIM)
softjoint_add_unit_test(NAME test_fw_app
  SOURCES joint_app_test.cpp building_blocks_test.cpp default_config_test.cpp
          ${fw_app}/src/joint_app.cpp ${fw_app}/src/work_stats.cpp ${generated}
  LIBS softjoint_closed_loop)
target_include_directories(test_fw_app PRIVATE ${fw_app}/include)
# The parameter record every board stores (flash sector, the Linux node's file): encoding, CRC, refusals.
softjoint_add_unit_test(NAME test_fw_param_record SOURCES param_record_test.cpp ${fw_app}/src/param_record.cpp)
target_include_directories(test_fw_param_record PRIVATE ${fw_app}/include)
