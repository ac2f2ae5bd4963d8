# System identification on the simulator (paper Sec. IV-A): library, command-line tool and its tests.
add_library(softjoint_sysid_lib STATIC rig.cpp fit.cpp sysid.cpp)
target_include_directories(softjoint_sysid_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(softjoint_sysid_lib PUBLIC softjoint_plant softjoint_core softjoint_eigen)
softjoint_project_warnings(softjoint_sysid_lib)

add_executable(softjoint_sysid sysid_main.cpp)
target_link_libraries(softjoint_sysid PRIVATE softjoint_sysid_lib)
softjoint_project_warnings(softjoint_sysid)

softjoint_add_unit_test(NAME test_sysid SOURCES fit_test.cpp sysid_test.cpp LIBS softjoint_sysid_lib)
