# The reference plant of design/PLANT.md (host only: heap and std:: allowed, deterministic per seed).
add_library(softjoint_plant STATIC plant.cpp plant_params.cpp pneumatics.cpp faults.cpp plant_checks.cpp)
target_include_directories(softjoint_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Only the core headers (ImuSample); not the core library, so the simulator does not depend on core sources.
target_include_directories(softjoint_plant PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(softjoint_plant PUBLIC softjoint_sim_common)
target_compile_definitions(softjoint_plant PRIVATE SOFTJOINT_PARAMS_DIR="${PROJECT_SOURCE_DIR}/sim_host/params")
softjoint_project_warnings(softjoint_plant)

# Prints PLANT.md's nominal checks measured on a parameter file.
add_executable(softjoint_plant_checks plant_checks_main.cpp)
target_link_libraries(softjoint_plant_checks PRIVATE softjoint_plant)
softjoint_project_warnings(softjoint_plant_checks)
