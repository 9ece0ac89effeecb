# The plots package (plots/) on tiny tables and traces written by the tests (label python). No SUMO needed.
# The tests import plots/ and sweep/ from the source root on PYTHONPATH; by hand:
#   PYTHONPATH=. /usr/bin/python3 tests/plots/test_seed_stats.py
set(packages "PYTHONPATH=${CMAKE_SOURCE_DIR}")  # where the tests find plots/ and sweep/
add_test(NAME plots_trace_breakdown COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_trace_breakdown.py)
set_tests_properties(plots_trace_breakdown PROPERTIES LABELS "python" TIMEOUT 120 ENVIRONMENT "${packages}")
add_test(NAME plots_episode_returns COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_episode_returns.py)
set_tests_properties(plots_episode_returns PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
add_test(NAME plots_probe COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_probe.py)
set_tests_properties(plots_probe PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
add_test(NAME plots_pilot_verdict COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_pilot_verdict.py)
set_tests_properties(plots_pilot_verdict PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
add_test(NAME plots_study_aims COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_study_aims.py)
set_tests_properties(plots_study_aims PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
add_test(NAME plots_close_following COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_close_following.py)
set_tests_properties(plots_close_following PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
add_test(NAME plots_ablation_table COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_ablation_table.py)
set_tests_properties(plots_ablation_table PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
# plots/seed_stats.py: IQM, stratified bootstrap, exact sign-flip test and Holm on known cases (label python).
add_test(NAME plots_seed_stats COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_seed_stats.py)
set_tests_properties(plots_seed_stats PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
# plots/safety_aims.py and plots/safety_stats.py: each aim across its boundary, pairs by seed (label python).
add_test(NAME plots_safety_stats COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_safety_stats.py)
set_tests_properties(plots_safety_stats PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
# plots/readme_results.py: README.md's results block is the table it prints from results/seeds/summary.csv (label python).
add_test(NAME plots_readme_results COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_results.py)
set_tests_properties(plots_readme_results PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
# configs/readme_table.py: configs/README.md's key tables are what the built `agent print-config` documents (label
# python; the script's folder on PYTHONPATH).
add_test(NAME plots_configs_readme COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_configs_readme.py)
set_tests_properties(plots_configs_readme PROPERTIES LABELS "python" TIMEOUT 60
                     ENVIRONMENT "LC_AGENT=$<TARGET_FILE:agent>;PYTHONPATH=${CMAKE_SOURCE_DIR}/configs")
