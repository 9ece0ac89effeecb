# The sweep package (sweep/, label python unless noted): tables, bootstrap intervals and curves over sweep folders
# the tests build, the sweep file and the runs' definitions, and tiny sweeps with real SUMO (labels sumo, sweep).
# The Python tests import the packages sweep/ and plots/ from the source root on PYTHONPATH; by hand:
#   PYTHONPATH=. /usr/bin/python3 tests/sweep/test_collect.py
set(LC_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy that runs the python/ package tests")
set(packages "PYTHONPATH=${CMAKE_SOURCE_DIR}")  # where the tests find sweep/ and plots/
# No module of sweep/ or plots/ imports another one that imports it back, directly or around a loop; none edits
# sys.path or imports a sibling by its bare name; each imports.
add_test(NAME sweep_imports COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_imports.py)
set_tests_properties(sweep_imports PROPERTIES LABELS "python" TIMEOUT 60 ENVIRONMENT "${packages}")
# sweep/collect.py and the modules it writes with: tables, intervals, curves, episode figures, over sweep folders
# the test builds and over the committed results/ in a sweep layout. No SUMO needed.
add_test(NAME sweep_collect COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_collect.py)
set_tests_properties(sweep_collect PROPERTIES LABELS "python" TIMEOUT 240 ENVIRONMENT "${packages}")
# sweep/sweep_file.py and run_state.check_definition: the file's errors, report_as, and a run folder trained with
# another configuration than its entry resolves to now (with the built `agent print-config`).
add_test(NAME sweep_file COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_file.py)
set_tests_properties(sweep_file PROPERTIES LABELS "python" TIMEOUT 120
                     ENVIRONMENT "LC_BUILD_DIR=${CMAKE_BINARY_DIR};${packages}")
# A tiny sweep run with `sweep.sh run --local 2`, stopped with SIGINT and continued (real SUMO; label sumo).
add_test(NAME sweep_local COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_local.sh ${CMAKE_BINARY_DIR})
set_tests_properties(sweep_local PROPERTIES LABELS "sumo;sweep" TIMEOUT 600)
# The same tiny sweep as a job array on a single-node Slurm started by the test (label slurm; as root).
add_test(NAME sweep_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_slurm.sh ${CMAKE_BINARY_DIR})
set_tests_properties(sweep_slurm PROPERTIES LABELS "slurm;sumo;sweep" TIMEOUT 1200)
# sweep/collect.py on the safety study's inputs: the safety columns (and older files without them), lambda's table
# and figure, evaluation-only runs. No SUMO needed.
add_test(NAME sweep_collect_safety COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_collect_safety.py)
set_tests_properties(sweep_collect_safety PROPERTIES LABELS "python" TIMEOUT 240 ENVIRONMENT "${packages}")
# Evaluation-only runs: shield_off = true and [[evals]] entries, their errors, run/status/list/check and Slurm's
# second array. No SUMO needed.
add_test(NAME sweep_evals COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_evals.py)
set_tests_properties(sweep_evals PROPERTIES LABELS "python" TIMEOUT 120
                     ENVIRONMENT "LC_BUILD_DIR=${CMAKE_BINARY_DIR};${packages}")
