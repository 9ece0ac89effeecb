# Unit tests of the agent program's pure parts: config, metrics, run files, the policy probe (agent/probe/), driving/
# (no SUMO).
add_executable(agent_app_tests train_config_test.cpp eval_metrics_test.cpp run_files_test.cpp lane_change_shield_test.cpp longitudinal_shield_test.cpp
  watcher_test.cpp env_options_config_test.cpp training_density_test.cpp policy_probe_test.cpp driving_test.cpp
  training_cost_test.cpp eval_shield_config_test.cpp config_layout_test.cpp)
target_link_libraries(agent_app_tests PRIVATE agent_app agent_probe GTest::gtest_main project_warnings)
target_compile_definitions(agent_app_tests PRIVATE LC_CONFIGS_DIR="${CMAKE_SOURCE_DIR}/configs"
                           LC_RESULTS_DIR="${CMAKE_SOURCE_DIR}/results")
gtest_discover_tests(agent_app_tests)
# Kernels the agent picks itself are checked against plain loops before use (the agent binary, no SUMO).
add_test(NAME blas_kernel_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blas_kernel_check.sh $<TARGET_FILE:agent>)
set_tests_properties(blas_kernel_check PROPERTIES LABELS "fault")
# A committed run config in the old layout trains, stops at an episode's end and resumes to the same run, byte for
# byte, as one run straight through (real SUMO through launch_scripts/train.sh; label sumo).
add_test(NAME committed_config_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/committed_config_resume.sh ${CMAKE_BINARY_DIR})
set_tests_properties(committed_config_resume PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400)
