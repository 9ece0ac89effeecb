# Protocol tests: codec and framing (pure), the socket server with a scripted environment over real
# sockets, and (label sumo) the real traci_bridge and rollout executables over a real SUMO.
add_executable(protocol_tests frame_test.cpp codec_test.cpp server_test.cpp)
target_link_libraries(protocol_tests PRIVATE bridge_server lc_common GTest::gtest_main Threads::Threads project_warnings)
gtest_discover_tests(protocol_tests DISCOVERY_TIMEOUT 30)
