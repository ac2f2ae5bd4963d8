cmake_minimum_required(VERSION 3.25)
project(softjoint VERSION 0.1.0 LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SoftjointHelpers)

option(SOFTJOINT_SANITIZE "Build host code with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SOFTJOINT_FUZZ "Build the libFuzzer targets only (clang; the fuzz preset)" OFF)
# Where the firmware preset puts its images; host tests that run the ARM images in QEMU look here.
set(SOFTJOINT_FIRMWARE_BINARY_DIR "${CMAKE_CURRENT_SOURCE_DIR}/build/firmware"
    CACHE PATH "Binary directory of the firmware preset")

softjoint_find_eigen()

add_subdirectory(core)
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(firmware)
else()
  if(SOFTJOINT_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined)
    # core is compiled before this point; sanitize it too.
    target_compile_options(softjoint_core PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=all)
  endif()
  # The fuzz preset: clang's libFuzzer coverage instrumentation on everything; only the fuzz targets' directories
  # (tests/fuzz links them with -fsanitize=fuzzer).
  # firmware/app: the boards' application is host code too (the Linux controller node runs it, tests/unit/fw_app).
  set(softjoint_host_dirs hal firmware/app sim_host tools tests benchmarks)
  if(SOFTJOINT_FUZZ)
    # No coverage feedback inside the solvers' numerics (tests/fuzz/coverage_ignorelist.txt says why).
    set(softjoint_fuzz_flags -fsanitize=fuzzer-no-link
        -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt)
    add_compile_options(${softjoint_fuzz_flags})
    target_compile_options(softjoint_core PRIVATE ${softjoint_fuzz_flags})
    set(softjoint_host_dirs hal firmware/app sim_host tests/fuzz)
  endif()
  enable_testing()
  find_package(GTest REQUIRED)
  foreach(dir ${softjoint_host_dirs})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endif()
