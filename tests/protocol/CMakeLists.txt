# Protocol tests that need Python: the generated files are fresh, and the C++ codec agrees with python3-canmatrix
# reading the DBC (through softjoint_frame_text, a text front end to the codec).
add_executable(softjoint_frame_text frame_text_tool.cpp)
target_link_libraries(softjoint_frame_text PRIVATE softjoint_core)
softjoint_project_warnings(softjoint_frame_text)

set(SOFTJOINT_PY /usr/bin/python3)
add_test(NAME protocol_generated_up_to_date
         COMMAND ${SOFTJOINT_PY} ${CMAKE_SOURCE_DIR}/protocol/generate.py --check)
add_test(NAME protocol_canmatrix_crosscheck
         COMMAND ${SOFTJOINT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_canmatrix_crosscheck.py
                 --tool $<TARGET_FILE:softjoint_frame_text> --dbc ${CMAKE_SOURCE_DIR}/protocol/softjoint.dbc)
set_tests_properties(protocol_generated_up_to_date protocol_canmatrix_crosscheck PROPERTIES LABELS "protocol")
add_test(NAME protocol_ctl_cli
         COMMAND ${SOFTJOINT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_ctl.py --tool $<TARGET_FILE:softjoint_frame_text>)
set_tests_properties(protocol_ctl_cli PROPERTIES LABELS "protocol" TIMEOUT 120)
# The DBC read by a strict reader (plain decimals only, every signal as the JSON says).
add_test(NAME protocol_dbc_strict COMMAND ${SOFTJOINT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_dbc_strict.py)
set_tests_properties(protocol_dbc_strict PROPERTIES LABELS "protocol")
