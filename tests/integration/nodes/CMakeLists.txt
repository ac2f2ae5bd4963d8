# The CAN nodes over SocketCAN (issue 5), each test one VM boot grouping its checks (see the scripts' headers):
#   nodes_demo_path   short table1 over the bus, bit-identical to the in-process run
#   nodes_can_utils   arm / move / disarm with cansend, canplayer replay, garbage, flood, emergency stop, timeout
#   nodes_supervisor  over-pressure (plant fault injection) and a killed plant node (real time)
#   nodes_params      parameter storage: a set survives a restart, a bad CRC or another schema is refused
# The node binaries: under the emulated VM the Debug + ASan ones are several times slower (and the real-time
# check needs a fast tick), so a sanitized build uses the host-release ones, which `./softjoint test` builds first;
# nodes_test.sh falls back to this build's own when they are missing.
if(SOFTJOINT_SANITIZE)
  set(SOFTJOINT_NODES_RELEASE_BIN "${CMAKE_SOURCE_DIR}/build/host-release/sim_host/nodes" CACHE PATH
      "Release node binaries (plant, controller, bus_compare, bus_finish) for the nodes integration tests")
  set(nodes_release_bin ${SOFTJOINT_NODES_RELEASE_BIN})
else()
  set(nodes_release_bin $<TARGET_FILE_DIR:softjoint_plant_node>)
endif()
set(nodes_own_bin $<TARGET_FILE_DIR:softjoint_plant_node>)
set(nodes_softjoint ${CMAKE_SOURCE_DIR}/softjoint)

add_test(NAME integration.nodes_demo_path
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_path_test.sh ${nodes_softjoint} ${nodes_release_bin} ${nodes_own_bin}
                 ${CMAKE_CURRENT_BINARY_DIR}/demo_path)
foreach(name can_utils supervisor params)
  add_test(NAME integration.nodes_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/nodes_test.sh ${nodes_softjoint} ${nodes_release_bin} ${nodes_own_bin}
                   ${CMAKE_CURRENT_BINARY_DIR}/${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_checks.sh)
endforeach()
# One VM at a time: each wants both cores, and two at once make the real-time check miss its deadlines.
set_tests_properties(integration.nodes_demo_path integration.nodes_can_utils integration.nodes_supervisor
                     integration.nodes_params
                     PROPERTIES LABELS integration TIMEOUT 480 RESOURCE_LOCK softjoint_vcan_vm)

# The nodes' files and helpers without a bus (raw run log, controller trace, latency histogram).
softjoint_add_unit_test(NAME nodes_files_test SOURCES nodes_files_test.cpp LIBS softjoint_nodes)
# The controller node's board (linux_port.hpp) on loopback buses: JointApp's parameter storage across restarts,
# refused records, the clock, lockstep ticks.
softjoint_add_unit_test(NAME linux_port_test SOURCES linux_port_test.cpp LIBS softjoint_nodes)

# The README's "Drive it yourself" script as printed, through `./softjoint sim --` (one VM boot; it also tests
# the sim verb). Uses the host-release nodes, which sim builds.
add_test(NAME integration.readme_drive_it_yourself
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_drive_test.sh ${nodes_softjoint} ${CMAKE_CURRENT_BINARY_DIR}/readme)
set_tests_properties(integration.readme_drive_it_yourself PROPERTIES LABELS integration TIMEOUT 480
                     RESOURCE_LOCK softjoint_vcan_vm)
