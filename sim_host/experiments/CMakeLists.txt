# The scenario runner of issue 4: the paper's experiments and ours, in the one-process closed loop.
add_library(softjoint_experiments STATIC experiments.cpp runner.cpp analysis.cpp json_writer.cpp fault_matrix.cpp
  soak.cpp)
target_include_directories(softjoint_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(softjoint_experiments PUBLIC softjoint_closed_loop softjoint_metrics softjoint_core)
softjoint_project_warnings(softjoint_experiments)

add_executable(softjoint_experiment experiment_main.cpp)
target_link_libraries(softjoint_experiment PRIVATE softjoint_experiments)
target_compile_definitions(softjoint_experiment PRIVATE SOFTJOINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
softjoint_project_warnings(softjoint_experiment)
