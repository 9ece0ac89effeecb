# Fault tests (labels fault and sumo): real sumo, real traci_bridge, the real launch scripts and sockets.
# SUMO killed mid-episode and restarted on the same port, the supervisor restarting SUMO and the bridge (dead or
# hung), reset fields at the edges of their ranges, a load SUMO rejects, launch-script errors.
if(TARGET traci_bridge)
  add_executable(fault_tests fault_stack.cpp reconnect_test.cpp reset_edges_test.cpp supervisor_test.cpp
    launch_errors_test.cpp heartbeat_test.cpp)
  target_include_directories(fault_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/protocol)
  target_compile_definitions(fault_tests PRIVATE
    LC_SUMO_NET_DIR="${SUMO_NET_DIR}" LC_BIN_DIR="${CMAKE_BINARY_DIR}/bin" LC_BUILD_DIR="${CMAKE_BINARY_DIR}"
    LC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(fault_tests PRIVATE lc_common test_support GTest::gtest_main Threads::Threads project_warnings)
  add_dependencies(fault_tests traci_bridge)
  gtest_discover_tests(fault_tests DISCOVERY_TIMEOUT 30
    PROPERTIES LABELS "fault;sumo" TIMEOUT 120 ENVIRONMENT SUMO_HOME=/usr/share/sumo)
endif()

# The reset ranges themselves (pure, no SUMO).
add_executable(reset_validation_tests reset_validation_test.cpp)
target_link_libraries(reset_validation_tests PRIVATE bridge_env_logic GTest::gtest_main project_warnings)
gtest_discover_tests(reset_validation_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS fault)

# The client's per-request reply timeouts against a bridge that never answers (no SUMO).
add_executable(reply_timeout_tests reply_timeout_test.cpp)
target_link_libraries(reply_timeout_tests PRIVATE lc_common GTest::gtest_main project_warnings)
gtest_discover_tests(reply_timeout_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS fault)

# SUMO, then the bridge, stopped with SIGSTOP during launch_scripts/train.sh and never resumed: the supervisor
# kills and restarts the hung process and the run finishes on its own (about 40 s each).
foreach(hung sumo bridge)
  add_test(NAME train_survives_${hung}_hang
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_survives_hangs.sh ${CMAKE_BINARY_DIR} ${hung})
  set_tests_properties(train_survives_${hung}_hang PROPERTIES LABELS "fault;sumo" TIMEOUT 240)
endforeach()
