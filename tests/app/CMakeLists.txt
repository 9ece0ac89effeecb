# Unit tests of the agent program's pure parts: config, metrics, run files (no SUMO).
add_executable(agent_app_tests train_config_test.cpp eval_metrics_test.cpp run_files_test.cpp lane_change_shield_test.cpp)
target_link_libraries(agent_app_tests PRIVATE agent_app GTest::gtest_main project_warnings)
target_compile_definitions(agent_app_tests PRIVATE LC_CONFIGS_DIR="${CMAKE_SOURCE_DIR}/configs")
gtest_discover_tests(agent_app_tests)
