# libFuzzer targets (issue 13): the CAN codec, the SLCAN codec, the JointNode fed frame sequences and ticks, and
# the parameter-file loaders. Seed corpora under corpus/<target>/.
#   fuzz preset (clang): fuzz_<target> are libFuzzer binaries (./softjoint fuzz runs them).
#   host preset: fuzz_<target> replay their corpus under g++'s ASan + UBSan (test fuzz.replay_<target>), and the
#   fuzz preset's binaries run briefly (fuzz.run_<target>; ./softjoint test builds that preset first).
set(fuzz_targets can_codec slcan joint_node param_files)
set(fuzz_libs_can_codec softjoint_core)
set(fuzz_libs_slcan softjoint_core)
set(fuzz_libs_joint_node softjoint_core)
set(fuzz_libs_param_files softjoint_closed_loop)
# Seconds each target runs inside ./softjoint test.
set(SOFTJOINT_FUZZ_TEST_SECONDS 4 CACHE STRING "libFuzzer run time per target in ./softjoint test")
set(SOFTJOINT_FUZZ_BIN "${CMAKE_SOURCE_DIR}/build/fuzz/tests/fuzz" CACHE PATH
    "Where the fuzz preset puts the libFuzzer binaries")

foreach(t ${fuzz_targets})
  if(SOFTJOINT_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} fuzz_${t}.cpp replay_main.cpp)
    add_test(NAME fuzz.replay_${t} COMMAND fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz.replay_${t} PROPERTIES LABELS fuzz)
    if(SOFTJOINT_SANITIZE)
      add_test(NAME fuzz.run_${t}
               COMMAND ${CMAKE_SOURCE_DIR}/tools/fuzz/run_target.sh ${SOFTJOINT_FUZZ_BIN}/fuzz_${t}
                       ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_BINARY_DIR}/run_${t}
                       ${SOFTJOINT_FUZZ_TEST_SECONDS})
      set_tests_properties(fuzz.run_${t} PROPERTIES LABELS fuzz TIMEOUT 120)
    endif()
  endif()
  target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs_${t}})
  softjoint_project_warnings(fuzz_${t})
endforeach()
