softjoint_add_unit_test(NAME test_plant
  SOURCES kv_file_test.cpp plant_params_test.cpp pneumatics_test.cpp plant_physics_test.cpp
          plant_sensors_test.cpp plant_faults_test.cpp
  LIBS softjoint_plant)
