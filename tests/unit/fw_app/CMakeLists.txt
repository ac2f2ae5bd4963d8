# The firmware application (firmware/app) on the host against a fake BoardPort, and its building blocks. The
# configuration the images boot with (ControllerConfig{}, the parameter table's defaults) is checked against the
# host loader reading the shipped parameter file.
softjoint_add_unit_test(NAME test_fw_app
  SOURCES joint_app_test.cpp building_blocks_test.cpp default_config_test.cpp
  LIBS softjoint_fw_app softjoint_closed_loop)
# The parameter record every board stores (flash sector, the Linux node's file): encoding, CRC, refusals.
softjoint_add_unit_test(NAME test_fw_param_record SOURCES param_record_test.cpp LIBS softjoint_fw_app)
