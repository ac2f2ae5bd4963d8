# The closed loop in one process (sim_host/closed_loop, sim_host/experiments): the parameter file, scenarios,
# the lockstep order, the analysis helpers, and a short closed-loop run (label `functional`).
softjoint_add_unit_test(NAME test_functional_closed_loop
  SOURCES controller_config_file_test.cpp scenario_test.cpp lockstep_test.cpp analysis_test.cpp
          closed_loop_steps_test.cpp fault_matrix_test.cpp soak_test.cpp
  LIBS softjoint_experiments
  LABELS functional)
