# Small CMake helpers shared by every directory.

# Warnings that every target written by this project must compile cleanly with.
function(softjoint_project_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wshadow -Wconversion -Wno-sign-conversion
                                           -Wdouble-promotion)
endfunction()

# Eigen is header-only; on the firmware build it is taken from the host's Debian package headers.
macro(softjoint_find_eigen)
  find_path(SOFTJOINT_EIGEN_INCLUDE_DIR Eigen/Core PATHS /usr/include/eigen3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  if(NOT TARGET softjoint_eigen)
    add_library(softjoint_eigen INTERFACE)
    target_include_directories(softjoint_eigen SYSTEM INTERFACE ${SOFTJOINT_EIGEN_INCLUDE_DIR})
  endif()
endmacro()

# softjoint_add_unit_test(NAME name SOURCES a.cpp b.cpp [LIBS x y] [LABELS l])
# One GoogleTest executable registered with ctest through gtest_discover_tests.
function(softjoint_add_unit_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE softjoint_core GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${T_NAME} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  softjoint_project_warnings(${T_NAME})
  include(GoogleTest)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()
