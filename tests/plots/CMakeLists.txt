# plots/ scripts on tiny traces written by the tests (label python). No SUMO needed.
add_test(NAME plots_trace_breakdown COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_trace_breakdown.py)
set_tests_properties(plots_trace_breakdown PROPERTIES LABELS "python" TIMEOUT 120)
add_test(NAME plots_episode_returns COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_episode_returns.py)
set_tests_properties(plots_episode_returns PROPERTIES LABELS "python" TIMEOUT 60)
add_test(NAME plots_probe COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_probe.py)
set_tests_properties(plots_probe PROPERTIES LABELS "python" TIMEOUT 60)
add_test(NAME plots_pilot_verdict COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_pilot_verdict.py)
set_tests_properties(plots_pilot_verdict PROPERTIES LABELS "python" TIMEOUT 60)
