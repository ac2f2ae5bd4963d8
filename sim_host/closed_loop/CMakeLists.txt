# The closed loop in one process: plant + joint controller in lockstep (no bus), scenarios, the controller's
# parameter file. Host only. The CAN nodes reuse the config loader, sensor inputs and scenarios.
add_library(softjoint_closed_loop STATIC controller_config_file.cpp scenario.cpp scenarios.cpp lockstep.cpp)
target_include_directories(softjoint_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(softjoint_closed_loop PUBLIC softjoint_core softjoint_plant softjoint_sim_common)
target_compile_definitions(softjoint_closed_loop PRIVATE SOFTJOINT_PARAMS_DIR="${PROJECT_SOURCE_DIR}/sim_host/params")
softjoint_project_warnings(softjoint_closed_loop)

# ./softjoint params: the one parameter table as text or JSON, and --check FILE against it.
add_executable(softjoint_params params_main.cpp)
target_link_libraries(softjoint_params PRIVATE softjoint_closed_loop)
softjoint_project_warnings(softjoint_params)
