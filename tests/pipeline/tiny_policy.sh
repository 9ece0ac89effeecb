#!/usr/bin/env bash
# The tiny policy that the pipeline tests which need some trained policy share (the ctest fixture tiny_policy):
# 200 steps of the tiny configuration with learning never started, so its actor is the seeded initial network
# (it drives into its leader within seconds), trained with an actuator lag and the actor blind to a_ego (both kept
# in the policy, which policy_probe.sh replays). Writes RUN_DIR (policy.lcp, checkpoints/latest.ckpt, config.toml,
# the stacks' logs), replacing what was there.
# Usage: tiny_policy.sh BUILD_DIR RUN_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
run="${2:?usage: tiny_policy.sh BUILD_DIR RUN_DIR}"
rm -rf "$run"
mkdir -p "$(dirname "$run")"
"$root/launch_scripts/train.sh" --bridges 1 --runs-dir "$(dirname "$run")" --run-name "$(basename "$run")" --seed 1 \
  --total-steps 200 "${tiny[@]}" --set agent.learning_starts=1000 --set env.accel_lag_alpha=0.2 \
  --set agent.actor_sees_accel=false >"$tmp/train.log" 2>&1 || { cat "$tmp/train.log" >&2; fail "training failed"; }
[ -s "$run/policy.lcp" ] && [ -s "$run/checkpoints/latest.ckpt" ] || fail "training left no policy or checkpoint"
echo "tiny policy: $run/policy.lcp"
