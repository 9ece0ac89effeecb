# Tests of the learner (no SUMO).
add_executable(agent_core_tests
  gradient_check_test.cpp
  loss_value_test.cpp
  nn_test.cpp
  float_kernels_test.cpp
  pid_lagrangian_test.cpp
  lagrange_multiplier_test.cpp
  phase_input_test.cpp
  replay_buffer_test.cpp
  checkpoint_test.cpp
  threading_test.cpp)
target_link_libraries(agent_core_tests PRIVATE agent_core GTest::gtest_main Threads::Threads project_warnings)
gtest_discover_tests(agent_core_tests TEST_PREFIX "agent.")

add_executable(agent_learning_tests learning_test.cpp)
target_link_libraries(agent_learning_tests PRIVATE agent_core GTest::gtest_main project_warnings)
gtest_discover_tests(agent_learning_tests TEST_PREFIX "agent." PROPERTIES LABELS learning TIMEOUT 240)

# The cost algorithms on a small constrained task: PIDLag and Lag hold the episode cost at its limit, the PID's
# ratchet at d = 0, a larger fixed penalty costs less.
add_executable(agent_constrained_learning_tests constrained_learning_test.cpp)
target_link_libraries(agent_constrained_learning_tests PRIVATE agent_core GTest::gtest_main project_warnings)
gtest_discover_tests(agent_constrained_learning_tests TEST_PREFIX "agent." PROPERTIES LABELS learning TIMEOUT 240)

# The multipliers' keys of the agent program's config (links the program's library).
add_executable(agent_lagrangian_config_tests lagrangian_config_test.cpp)
target_link_libraries(agent_lagrangian_config_tests PRIVATE agent_app GTest::gtest_main project_warnings)
gtest_discover_tests(agent_lagrangian_config_tests TEST_PREFIX "agent.")

# The critics read on recorded states (`agent critics`, agent/probe/).
add_executable(agent_critic_reading_tests critic_reading_test.cpp)
target_link_libraries(agent_critic_reading_tests PRIVATE agent_probe GTest::gtest_main project_warnings)
gtest_discover_tests(agent_critic_reading_tests TEST_PREFIX "agent.")

# Counts heap allocations inside gradient steps (interposes malloc: its own executable).
add_executable(agent_no_allocation_tests no_allocation_test.cpp)
target_link_libraries(agent_no_allocation_tests PRIVATE agent_core GTest::gtest_main project_warnings)
gtest_discover_tests(agent_no_allocation_tests TEST_PREFIX "agent.")
