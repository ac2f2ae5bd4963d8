# The one parameter table (core/src/joint/parameter_table.cpp) and the places derived from it: the committed JSON
# (protocol/params.json, from which protocol_generated_up_to_date checks the DBC and PROTOCOL.md), ctl's list, and
# `softjoint_params --check`.
foreach(what json ctl check)
  add_test(NAME params.${what}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_params.py --tool $<TARGET_FILE:softjoint_params>
                   ${what})
  set_tests_properties(params.${what} PROPERTIES LABELS "protocol" TIMEOUT 120)
endforeach()

# The firmware build takes its configuration from core alone: its build files name no Python and nothing under
# sim_host/ (it used to run a Python scrape of the host loader over sim_host/params/controller_tuned.ini).
add_test(NAME params.firmware_build_reads_no_sim_host_and_runs_no_python
         COMMAND /bin/sh -c "f='${SOFTJOINT_FIRMWARE_BINARY_DIR}/build.ninja'; test -f \"$f\" || { echo \"no $f: build the firmware preset\"; exit 1; }; if grep -n -E 'python|/sim_host/' \"$f\"; then exit 1; fi; echo \"$f: no python, no sim_host\"")
set_tests_properties(params.firmware_build_reads_no_sim_host_and_runs_no_python PROPERTIES LABELS "firmware")
