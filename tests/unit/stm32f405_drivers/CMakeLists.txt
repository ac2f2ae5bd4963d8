# The stm32f405 drivers' pure arithmetic (bit timing, filters, DAC mapping, ADC scaling, IMU conversion, IWDG),
# compiled for the host from firmware/boards/stm32f405/portable. Suites are named Stm32*.
set(portable ${PROJECT_SOURCE_DIR}/firmware/boards/stm32f405/portable)
softjoint_add_unit_test(NAME test_stm32f405_drivers
  SOURCES can_bit_timing_test.cpp valve_dac_map_test.cpp pressure_scale_test.cpp icm42688_convert_test.cpp
          iwdg_config_test.cpp timer_division_test.cpp
          ${portable}/can_bit_timing.cpp ${portable}/valve_dac_map.cpp ${portable}/pressure_scale.cpp
          ${portable}/icm42688_convert.cpp ${portable}/iwdg_config.cpp
          ${portable}/timer_division.cpp
  LIBS softjoint_hal)
target_include_directories(test_stm32f405_drivers PRIVATE ${portable} ${PROJECT_SOURCE_DIR}/firmware/app/include)
