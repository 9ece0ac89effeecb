# Protocol tests: codec and framing (pure), the socket server with a scripted environment over real
# sockets, and (label sumo) the real traci_bridge and rollout executables over a real SUMO.
add_executable(protocol_tests frame_test.cpp codec_test.cpp step_reply_text_test.cpp server_test.cpp)
target_link_libraries(protocol_tests PRIVATE bridge_server lc_common GTest::gtest_main Threads::Threads project_warnings)
gtest_discover_tests(protocol_tests DISCOVERY_TIMEOUT 30)

# Over a real SUMO: the traci_bridge and rollout executables (built by their own targets).
if(TARGET traci_bridge AND TARGET rollout)
  add_executable(protocol_sumo_tests bridge_sumo_test.cpp rollout_test.cpp)
  target_compile_definitions(protocol_sumo_tests PRIVATE
    LC_SUMO_NET_DIR="${SUMO_NET_DIR}" LC_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    LC_ROLLOUT_DIR="${CMAKE_SOURCE_DIR}/rollout")
  target_link_libraries(protocol_sumo_tests PRIVATE lc_common test_support GTest::gtest_main Threads::Threads
    project_warnings)
  add_dependencies(protocol_sumo_tests traci_bridge rollout)
  gtest_discover_tests(protocol_sumo_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS sumo TIMEOUT 120)
endif()
