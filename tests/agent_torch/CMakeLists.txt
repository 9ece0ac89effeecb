# The agent's gradient step against PyTorch autograd (label "torch"): agent_step_dump writes one
# PasacAgent::update() (weights, batch, noise, losses, gradients, weights after), and
# bench/agent/torch_step_check.py redoes it in float64 and compares. Skipped (exit 77) when /usr/bin/python3
# cannot import torch (Debian's python3-torch; bench/run.sh agent installs it).
# agent_step_dump is defined in bench/agent (added after tests/; the generator expression resolves it).
set(check_script ${CMAKE_SOURCE_DIR}/bench/agent/torch_step_check.py)
set(runner ${CMAKE_CURRENT_SOURCE_DIR}/run_check.sh)
# name, array moved by the self-test ("-" for none), agent_step_dump options
set(cases
  "pasac_pidlag_step|-|--seed 7"
  "pasac_step|-|--algorithm pasac --seed 2"
  "options_step|-|--seed 11 --warmup 5 --log-std-max -0.03 --critic-action-raw --actor-blind-accel --logprob-without-scale --pid-form incremental"
  "unscaled_first_step|-|--seed 3 --warmup 0 --no-normalize --batch 64 --hidden 64 --transitions 500"
  "forward_kl_step|-|--seed 5 --lane-change-forward-kl"
  "forward_kl_pasac_step|-|--algorithm pasac --seed 6 --lane-change-forward-kl --critic-action-raw"
  "perturbed_gradient_caught|grad.q1.layer2.weight|--seed 7"
  "perturbed_actor_step_caught|after.actor.layer1.weight|--seed 7")
foreach(entry IN LISTS cases)
  string(REPLACE "|" ";" fields "${entry}")
  list(GET fields 0 name)
  list(GET fields 1 perturb)
  list(GET fields 2 options)
  separate_arguments(options UNIX_COMMAND "${options}")
  add_test(NAME agent_torch.${name}
           COMMAND ${runner} $<TARGET_FILE:agent_step_dump> ${check_script} ${CMAKE_CURRENT_BINARY_DIR}/${name}
                   ${perturb} ${options})
  set_tests_properties(agent_torch.${name} PROPERTIES LABELS torch SKIP_RETURN_CODE 77 TIMEOUT 120
                       ENVIRONMENT LC_BLAS_CORE=keep)
endforeach()
