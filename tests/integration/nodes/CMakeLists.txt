# The CAN nodes over SocketCAN (issue 5): one VM boot per test, each grouping its checks.
set(SOFTJOINT_NODES_BIN $<TARGET_FILE_DIR:softjoint_plant_node>)
add_test(NAME integration.nodes_demo_path
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_path_test.sh ${CMAKE_SOURCE_DIR}/softjoint ${SOFTJOINT_NODES_BIN}
                 ${CMAKE_CURRENT_BINARY_DIR}/demo_path)
set_tests_properties(integration.nodes_demo_path PROPERTIES LABELS integration TIMEOUT 900)
add_test(NAME integration.nodes_supervisor
         COMMAND ${CMAKE_SOURCE_DIR}/softjoint vcan --timeout 1400 --
                 ${CMAKE_CURRENT_SOURCE_DIR}/supervisor_checks.sh ${SOFTJOINT_NODES_BIN}
                 ${CMAKE_CURRENT_BINARY_DIR}/supervisor)
set_tests_properties(integration.nodes_supervisor PROPERTIES LABELS integration TIMEOUT 1500)
