#!/usr/bin/env bash
# Smoke test of the whole pipeline with real processes: launch_scripts/train.sh (SUMO + traci_bridge +
# agent train, a tiny budget), a resume, then launch_scripts/eval.sh (policy + SUMO's own driver), and the
# files each must leave. Usage: pipeline_smoke.sh BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

"$root/launch_scripts/train.sh" --runs-dir "$tmp/runs" --run-name smoke --total-steps 1000 --shield "${tiny[@]}" \
  --set train.checkpoint_every_steps=500 --set env.ego_lane_change_mode=512
run="$tmp/runs/smoke"
for f in config.toml progress.csv episodes.csv train.log checkpoints/latest.ckpt checkpoints/step_000000500.ckpt policy.lcp; do
  [ -s "$run/$f" ] || fail "training left no $run/$f"
done
[ "$(config_value "$run/config.toml" train total_steps)" = 1000 ] || fail "config.toml does not hold --total-steps 1000"
[ "$(config_value "$run/config.toml" shield lane_change)" = true ] || fail "config.toml does not hold --shield"
[ "$(config_value "$run/config.toml" env ego_lane_change_mode)" = 512 ] || fail "config.toml does not hold env.ego_lane_change_mode"
head -1 "$run/progress.csv" | grep -q 'charts/episodic_return.*losses/qf1_loss.*lagrangian/lambda' || fail "progress.csv header"
[ "$(tail -n +2 "$run/progress.csv" | wc -l)" -eq 5 ] || fail "progress.csv should have 5 rows (every 200 of 1000 steps)"
[ "$(tail -n +2 "$run/episodes.csv" | wc -l)" -ge 1 ] || fail "episodes.csv has no finished episode"
last_lambda="$(tail -1 "$run/progress.csv" | awk -F, '{print $(NF-1)}')"
awk -v l="$last_lambda" 'BEGIN { exit !(l > 0.001) }' || fail "lambda did not rise above its initial 0.001 (got $last_lambda)"

# Resume to 1400 steps: the step counter continues, rows are appended.
"$root/launch_scripts/train.sh" --resume "$run" --total-steps 1400
[ "$(tail -1 "$run/progress.csv" | cut -d, -f1)" -eq 1400 ] || fail "resume did not continue to step 1400"
grep -q 'resumed .* at env step 1000' "$run/train.log" || fail "train.log does not record the resume at step 1000"

"$root/launch_scripts/eval.sh" --bridges 1 --policy "smoke=$run/policy.lcp" --episodes 2 --densities 15 --out "$tmp/eval" \
  --set eval.trace_episodes=2 2>&1 | tee "$tmp/eval1.log"
head -1 "$tmp/eval/eval.csv" | grep -qx 'density,controller,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes,avg_cost,avg_constraint_cost,cost_limit,shield_capped_frac,shield_cut_mean_mps2,lane_changes_refused,lane_changes_masked' \
  || fail "eval.csv header"
grep -q '^15,smoke,2,' "$tmp/eval/eval.csv" || fail "eval.csv has no row for the policy"
grep -q '^15,sumo,2,' "$tmp/eval/eval.csv" || fail "eval.csv has no row for SUMO's driver"
grep -q '| 15 | sumo | ours | 2 |' "$tmp/eval/eval.md" || fail "eval.md table"
[ "$(tail -n +2 "$tmp/eval/eval_episodes.csv" | wc -l)" -eq 4 ] || fail "eval_episodes.csv should list 4 episodes"
[ -s "$tmp/eval/traces/smoke_d15.csv" ] && [ -s "$tmp/eval/traces/sumo_d15.csv" ] || fail "traces missing"
# The policy keeps its training shield: evaluation says so, and no lane change is commanded from a state whose
# target-lane gap is under 10 m or whose target-lane TTC is under 2.7 s (the row before the command).
grep -q 'smoke: lane-change shield on' "$tmp/eval1.log" || fail "evaluation does not report the policy's lane-change shield"
grep -q 'smoke: ego lane-change mode 512' "$tmp/eval1.log" || fail "evaluation does not use the policy's lane-change mode 512"
awk -F, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    if ($col["lane_change_commanded"] == 1 && prev_episode == $col["episode"]) {
      ++commands
      v = prev[col["v_ego"]]; dr = prev[col["d_R1"]]; df = prev[col["d_F1"]]
      rc = prev[col["v_R1"]] - v; fc = v - prev[col["v_F1"]]
      if (dr < 10 || df < 10 || (rc > 0 && dr / rc < 2.7) || (fc > 0 && df / fc < 2.7)) bad = 1
    }
    split($0, prev, ","); prev_episode = $col["episode"]
  }
  END { printf "shielded lane-change commands in the smoke traces: %d\n", commands; exit bad }' \
  "$tmp/eval/traces/smoke_d15.csv" || fail "the shielded policy commanded a lane change into an unsafe gap"
[ -s "$tmp/eval/plots/smoke_d15_first.png" ] && [ -s "$tmp/eval/plots/sumo_d15_first.png" ] || fail "episode plots missing"
# A second evaluation into the same folder replaces its own rows and keeps the others.
"$root/launch_scripts/eval.sh" --bridges 1 --no-sumo-driver --policy "smoke=$run/policy.lcp" --episodes 1 --densities 15 \
  --out "$tmp/eval"
[ "$(grep -c '^15,smoke,' "$tmp/eval/eval.csv")" -eq 1 ] && grep -q '^15,smoke,1,' "$tmp/eval/eval.csv" \
  || fail "the second evaluation did not replace the policy's row"
grep -q '^15,sumo,2,' "$tmp/eval/eval.csv" || fail "the second evaluation lost SUMO's row"
[ "$(tail -n +2 "$tmp/eval/eval_episodes.csv" | wc -l)" -eq 3 ] || fail "eval_episodes.csv should now list 1 + 2 episodes"
grep -q '| 15 | sumo | ours | 2 |' "$tmp/eval/eval.md" && grep -q '| 15 | smoke | ours | 1 |' "$tmp/eval/eval.md" \
  || fail "eval.md does not show both rows"

"$root/launch_scripts/plots.sh" --train "smoke=$run" --out "$tmp/plots"
[ -s "$tmp/plots/training_curves.png" ] || fail "no training curve drawn"
echo "pipeline smoke test passed"
