#!/usr/bin/env bash
# The longitudinal shield, the actuator lag and the collision cost with real SUMO, bridges and the launch scripts:
#  1. a tiny training run with env.collision_cost at a high density (random actions): every episode that ends in
#     a collision carries at least that cost in episodes.csv;
#  2. a tiny training run with the shield and a lag: its policy keeps both, and an evaluation with a config that
#     does not name them still applies them: every executed acceleration is the lagged command (but at a standstill);
#  3. a committed policy (trained without the shield) evaluated with eval.longitudinal_shield and a long kept gap:
#     every command is at most the shield's cap from the state before it, and the cap binds;
#  4. agent.longitudinal_shield_replay = "proposed" with agent.longitudinal_shield_penalty: the training return
#     carries the penalty of the caps.
# Usage: longitudinal_shield.sh BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

# 1. Collision cost: random actions only (learning never starts) at 40 veh/km collide often.
"$root/launch_scripts/train.sh" --bridges 1 --runs-dir "$tmp/runs" --run-name crash --total-steps 1500 "${tiny[@]}" \
  --set agent.learning_starts=2000 --set env.density_veh_per_km=40 --set env.collision_cost=50
[ "$(config_value "$tmp/runs/crash/config.toml" env collision_cost)" = 50.0 ] || fail "config.toml does not hold env.collision_cost"
awk -F, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  $col["collided"] == 1 { ++crashes; if ($col["cost"] < 50) bad = 1 }
  END { printf "collided episodes: %d\n", crashes; exit (bad || crashes == 0) }' "$tmp/runs/crash/episodes.csv" \
  || fail "no collision, or a collided episode without the collision cost, in episodes.csv"

# 2. Shield and lag, kept with the policy.
"$root/launch_scripts/train.sh" --bridges 1 --runs-dir "$tmp/runs" --run-name shield --total-steps 800 "${tiny[@]}" \
  --set agent.learning_starts=300 --set agent.longitudinal_shield=true --set agent.longitudinal_shield_gap_m=150 \
  --set env.accel_lag_alpha=0.3 --set env.density_veh_per_km=30
policy="$tmp/runs/shield/policy.lcp"
[ -s "$policy" ] || fail "training left no policy"
"$root/launch_scripts/eval.sh" --bridges 1 --no-sumo-driver --policy "p=$policy" --episodes 3 --densities 30 \
  --out "$tmp/eval" --set eval.trace_episodes=3 --set env.time_limit_s=40 2>&1 | tee "$tmp/eval.log"
grep -q 'p: longitudinal shield on (speed bound: braking at 0.5 m/s^2 matches the leader 150 m behind it)' "$tmp/eval.log" \
  || fail "evaluation does not report the policy's longitudinal shield"
grep -q 'p: ego lane-change mode 0, actuator lag 0.3' "$tmp/eval.log" || fail "evaluation does not use the policy's lag"
# The lag is applied (cap 0 in this awk check: the tiny policy brakes to a standstill and is never capped).
awk -F, '
  function max(a, b) { return a > b ? a : b }
  function min(a, b) { return a < b ? a : b }
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    if (prev_episode == $col["episode"]) {
      ++steps
      a = prev[col["a_ego"]]
      lagged = a + 0.3 * (min(5, max(-9.8, $col["accel_commanded_mps2"])) - a)
      # (a collision step, and a step that ends at a standstill, execute what SUMO could)
      if ($col["collided"] != 1 && $col["ego_speed_mps"] > 0 && (lagged - $col["accel_executed_mps2"])^2 > 1e-8) {
        ++unlagged; printf "step %d: executed %g, lagged command %g\n", $col["step"], $col["accel_executed_mps2"], lagged
      }
    }
    split($0, prev, ","); prev_episode = $col["episode"]
  }
  END { printf "steps %d, not lagged %d\n", steps, unlagged; exit (steps == 0 || unlagged > 0) }' \
  "$tmp/eval/traces/p_d30.csv" || fail "an executed acceleration that is not the lagged command"

# 3. The cap, on a policy that drives at speed: a committed one, with the shield given at evaluation and a kept
# gap of 150 m, so that it binds whenever the ego is faster than a leader within 150 m.
"$root/launch_scripts/eval.sh" --bridges 1 --no-sumo-driver --policy "c=$root/results/policies/pasac_pidlag_shield_rcoll_blind.lcp" \
  --episodes 2 --densities 18 --out "$tmp/eval_cap" --set eval.trace_episodes=2 --set env.time_limit_s=40 \
  --set eval.longitudinal_shield=on --set agent.longitudinal_shield_gap_m=150 2>&1 | tee "$tmp/eval_cap.log"
grep -q 'c: longitudinal shield on (speed bound: braking at 0.5 m/s^2 matches the leader 150 m behind it)' "$tmp/eval_cap.log" \
  || fail "evaluation does not report the shield eval.longitudinal_shield gives"
awk -F, '
  function max(a, b) { return a > b ? a : b }
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    if (prev_episode == $col["episode"]) {
      ++steps
      v = prev[col["v_ego"]]; room = prev[col["d_F0"]] - 150; lead = max(0, prev[col["v_F0"]])
      cap = ((room > 0 ? lead + sqrt(2 * 0.5 * room) : lead) - v) / 0.1  # no lag: the cap is on the command itself
      cmd = $col["accel_commanded_mps2"]
      if (cap < 5) {
        ++capped
        if (cmd > max(cap, -9.8) + 1e-6) { ++over; printf "step %d: command %g above the cap %g\n", $col["step"], cmd, cap }
      }
    }
    split($0, prev, ","); prev_episode = $col["episode"]
  }
  END { printf "steps %d, capped %d, over the cap %d\n", steps, capped, over; exit (capped < 20 || over > 0) }' \
  "$tmp/eval_cap/traces/c_d18.csv" || fail "a command above the shield's cap, or a cap that never bound"
# 4. Learning from the caps: with the proposed acceleration in the replay and a penalty per m/s^2 of cut,
# random actions (learning never starts) behind a 150 m kept gap are cut often: with r_collision in both, the
# training return of an episode is its return minus the penalties, never more.
"$root/launch_scripts/train.sh" --bridges 1 --runs-dir "$tmp/runs" --run-name penalty --total-steps 800 "${tiny[@]}" \
  --set agent.learning_starts=2000 --set agent.longitudinal_shield=true --set agent.longitudinal_shield_gap_m=150 \
  --set agent.longitudinal_shield_replay=proposed --set agent.longitudinal_shield_penalty=1 \
  --set env.density_veh_per_km=30 --set env.reward_collision=include
[ "$(config_value "$tmp/runs/penalty/config.toml" shield longitudinal_replay)" = '"proposed"' ] \
  || fail "config.toml does not hold shield.longitudinal_replay"
awk -F, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    ++episodes; cut = $col["return"] - $col["train_return"]
    if (cut < -1e-6) bad = 1
    if (cut > 1) ++penalised
  }
  END { printf "episodes %d, penalised %d\n", episodes, penalised; exit (bad || penalised == 0) }' \
  "$tmp/runs/penalty/episodes.csv" || fail "no shield penalty in the training return, or a training return above the return"
echo "longitudinal shield test passed"
