# SumoEnvironment against real SUMO (each test starts its own sumo). ctest label: sumo.
add_executable(sumo_env_tests sumo_env_fixture.cpp state_test.cpp control_test.cpp episode_test.cpp
  ssm_test.cpp errors_test.cpp lane_change_mode_test.cpp accel_lag_test.cpp)
target_link_libraries(sumo_env_tests PRIVATE bridge_env test_support GTest::gtest_main project_warnings)
target_compile_definitions(sumo_env_tests PRIVATE LC_SUMO_NET_DIR="${SUMO_NET_DIR}")
gtest_discover_tests(sumo_env_tests PROPERTIES LABELS sumo ENVIRONMENT SUMO_HOME=/usr/share/sumo)
