# The three-process pipeline through the launch scripts with real SUMO and bridges. Each script starts with lib.sh
# (its arguments, a temporary folder removed on exit, the tiny configuration of tiny.toml).
# The fixture tiny_policy: one untrained tiny policy (tiny_policy.sh), trained once for the tests that only need
# some policy (they take its folder as their second argument), removed after the last of them.
set(tiny_policy_run ${CMAKE_CURRENT_BINARY_DIR}/tiny_policy)
add_test(NAME pipeline_tiny_policy
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tiny_policy.sh ${CMAKE_BINARY_DIR} ${tiny_policy_run})
set_tests_properties(pipeline_tiny_policy PROPERTIES LABELS "sumo;pipeline" TIMEOUT 120 FIXTURES_SETUP tiny_policy)
add_test(NAME pipeline_tiny_policy_cleanup COMMAND ${CMAKE_COMMAND} -E rm -r -f ${tiny_policy_run})
set_tests_properties(pipeline_tiny_policy_cleanup PROPERTIES LABELS "sumo;pipeline" FIXTURES_CLEANUP tiny_policy)
# Train, resume, evaluate and plot with a tiny budget, and the files each must leave (label sumo).
add_test(NAME pipeline_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_smoke.sh ${CMAKE_BINARY_DIR})
set_tests_properties(pipeline_smoke PROPERTIES LABELS "sumo;pipeline" TIMEOUT 300)
# agent train killed with SIGKILL during a checkpoint write, then resumed (label fault).
add_test(NAME checkpoint_sigkill COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_sigkill.sh ${CMAKE_BINARY_DIR})
set_tests_properties(checkpoint_sigkill PROPERTIES LABELS "sumo;fault" TIMEOUT 400)
# SUMO and a bridge killed during training and evaluation; both finish on their own (label fault).
add_test(NAME train_survives_faults COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_survives_faults.sh ${CMAKE_BINARY_DIR})
set_tests_properties(train_survives_faults PROPERTIES LABELS "sumo;fault" TIMEOUT 600)
# The longitudinal shield, the actuator lag and the collision cost through training and evaluation (label sumo).
add_test(NAME longitudinal_shield COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/longitudinal_shield.sh ${CMAKE_BINARY_DIR})
set_tests_properties(longitudinal_shield PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400)
# Evaluation traces of every episode that ends in a collision, beyond the first eval.trace_episodes (label sumo).
add_test(NAME eval_collision_traces
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval_collision_traces.sh ${CMAKE_BINARY_DIR} ${tiny_policy_run})
set_tests_properties(eval_collision_traces PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400 FIXTURES_REQUIRED tiny_policy)
# agent probe repeats a real evaluation trace exactly, sweeps state entries and refuses bad input (label sumo).
add_test(NAME policy_probe COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/policy_probe.sh ${CMAKE_BINARY_DIR} ${tiny_policy_run})
set_tests_properties(policy_probe PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400 FIXTURES_REQUIRED tiny_policy)
# The interventions of the shields and SUMO in episodes.csv, eval.csv and eval_episodes.csv, eval.longitudinal_shield's
# values, a resume of an older episodes.csv, and the cost that sees every crash (label sumo).
add_test(NAME interventions COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interventions.sh ${CMAKE_BINARY_DIR})
set_tests_properties(interventions PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400)
