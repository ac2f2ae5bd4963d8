# Small host-only helpers shared by the simulator and the host tools (parameter-file reader).
add_library(softjoint_sim_common STATIC kv_file.cpp)
target_include_directories(softjoint_sim_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
softjoint_project_warnings(softjoint_sim_common)
