# The one parameter table (core/src/joint/parameter_table.cpp) and the places derived from it: the committed JSON
# (protocol/params.json, from which protocol_generated_up_to_date checks the DBC and PROTOCOL.md), ctl's list, and
# `softjoint_params --check`.
foreach(what json ctl check)
  add_test(NAME params.${what}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_params.py --tool $<TARGET_FILE:softjoint_params>
                   ${what})
  set_tests_properties(params.${what} PROPERTIES LABELS "protocol" TIMEOUT 120)
endforeach()
