# The whole three-process pipeline through the launch scripts, with a tiny budget (label sumo).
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
add_test(NAME eval_collision_traces COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval_collision_traces.sh ${CMAKE_BINARY_DIR})
set_tests_properties(eval_collision_traces PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400)
# agent probe repeats a real evaluation trace exactly, sweeps state entries and refuses bad input (label sumo).
add_test(NAME policy_probe COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/policy_probe.sh ${CMAKE_BINARY_DIR})
set_tests_properties(policy_probe PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400)
# The interventions of the shields and SUMO in episodes.csv, eval.csv and eval_episodes.csv, eval.longitudinal_shield's
# values, a resume of an older episodes.csv, and the cost that sees every crash (label sumo).
add_test(NAME interventions COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interventions.sh ${CMAKE_BINARY_DIR})
set_tests_properties(interventions PROPERTIES LABELS "sumo;pipeline" TIMEOUT 400)
