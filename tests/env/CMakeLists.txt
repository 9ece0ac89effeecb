# Unit tests of the environment's pure logic (no SUMO).
add_executable(env_logic_tests reward_test.cpp ttc_test.cpp observation_test.cpp episode_layout_test.cpp
  episode_rules_test.cpp actuator_test.cpp)
target_link_libraries(env_logic_tests PRIVATE bridge_env_logic GTest::gtest_main project_warnings)
gtest_discover_tests(env_logic_tests)
