#!/usr/bin/env bash
# Faults during a real run (launch_scripts/train.sh and eval.sh with two supervised SUMO + traci_bridge
# stacks): SUMO of stack 1 killed with SIGKILL mid-episode, later the bridge of stack 2. The run must
# finish its step budget on its own, log the interrupted episodes as such, and keep stepping the other
# bridge meanwhile; an evaluation whose SUMO is killed must still report exactly the episodes asked for.
# Usage: train_survives_faults.sh BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
train_pid="" eval_pid=""
at_exit 'stop "$eval_pid"; stop "$train_pid"'  # a failed check leaves neither running
run="$tmp/runs/faults"
# The budget must outlast the second outage by a wide margin whatever the machine's speed: a reconnection
# takes 1-3 s of wall time (the supervisor's restart, the bridge's start, then the agent's next attempt, at
# most retry_max_s later), and one bridge left steps up to about 4,000 times a second on a fast machine:
# up to 12,000 steps, against the 20,000 the budget leaves after the second kill.
total=24000
small=("${tiny[@]}" --set connection.retry_initial_s=0.1 --set connection.retry_max_s=0.2
       --set agent.buffer_capacity=20000 --set train.log_every_steps=100 --set train.checkpoint_every_steps=1000)

# The last step in progress.csv (0 before the first row).
last_step() { tail -n +2 "$run/progress.csv" 2>/dev/null | tail -1 | cut -d, -f1 | grep -E '^[0-9]+$' || echo 0; }
# Waits until progress.csv passes step $1 (train.sh must still run).
wait_step() {
  local deadline=$((SECONDS + 180))
  while [ "$(last_step)" -lt "$1" ]; do
    kill -0 "$train_pid" 2>/dev/null || { cat "$tmp/train.log" >&2; fail "train.sh ended before step $1"; }
    [ $SECONDS -lt $deadline ] || fail "training did not reach step $1 within 180 s"
    sleep 0.1
  done
}
# Waits until train.log holds $2 lines matching $1 (train.sh must still run).
wait_log() {
  local deadline=$((SECONDS + 120))
  while [ "$(grep -c -- "$1" "$run/train.log" || true)" -lt "$2" ]; do
    kill -0 "$train_pid" 2>/dev/null || { tail -20 "$run/train.log" >&2; fail "train.sh ended before train.log had '$1' (x$2)"; }
    [ $SECONDS -lt $deadline ] || { tail -20 "$run/train.log" >&2; fail "train.log has no '$1' (x$2) within 120 s"; }
    sleep 0.1
  done
}

"$root/launch_scripts/train.sh" --bridges 2 --runs-dir "$tmp/runs" --run-name faults --total-steps "$total" \
  "${small[@]}" >"$tmp/train.log" 2>&1 &
train_pid=$!

wait_step 1000
sumo1="$(cat "$run/stack1/sumo.pid")"
kill -KILL "$sumo1"
echo "killed SUMO of stack 1 (pid $sumo1) at step $(last_step)"
wait_log "failed during" 1
down_at="$(last_step)"
wait_log "serving again" 1
echo "stack 1 serving again at step $(last_step) (was down from step $down_at)"

wait_step $(( $(last_step) + 200 ))
bridge2="$(cat "$run/stack2/bridge.pid")"
kill -KILL "$bridge2"
echo "killed the bridge of stack 2 (pid $bridge2) at step $(last_step)"
wait_log "serving again" 2

wait "$train_pid" || { tail -30 "$tmp/train.log" >&2; fail "train.sh failed after the faults"; }
[ "$(last_step)" -eq "$total" ] || fail "the run stopped at step $(last_step), not $total"
grep -q "done after $total env steps" "$run/train.log" || fail "train.log does not end with done"
grep -Eq "sumo.* died|died.*sumo" "$run/stack1/supervisor.log" || fail "stack1/supervisor.log does not say SUMO died"
grep -Eq "traci_bridge.* died|died.*traci_bridge" "$run/stack2/supervisor.log" || fail "stack2/supervisor.log does not say the bridge died"
# Each failure mid-episode interrupts that episode; one that lands during a reset interrupts none.
failures="$(grep -c "failed during" "$run/train.log")"
during_step="$(grep -c "failed during step" "$run/train.log" || true)"
[ "$failures" -eq 2 ] || fail "train.log reports $failures bridge failures, expected 2"
interrupted="$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["interrupted"] == 1' "$run/episodes.csv" | wc -l)"
[ "$interrupted" -eq "$during_step" ] ||
  fail "episodes.csv marks $interrupted episodes interrupted for $during_step failures during a step"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["interrupted"] == 1 && $col["collided"] == 1 { exit 1 }' \
  "$run/episodes.csv" || fail "an interrupted episode is logged as a collision"
echo "episodes interrupted: $interrupted; $(grep -c 'serving again' "$run/train.log") reconnections"

# Evaluation with a fault: every episode is still in the table, once. The tiny policy crashes within a few
# seconds of driving, so both shields keep its episodes to their full 120 s (9,600 steps in all): the kill
# half a second in lands long before the end.
policy="$run/policy.lcp"
"$root/launch_scripts/eval.sh" --bridges 1 --policy "faults=$policy" --no-sumo-driver --episodes 8 --densities 15 \
  --out "$tmp/eval" --set env.time_limit_s=120 --set eval.lane_change_shield=true \
  --set eval.longitudinal_shield=on >"$tmp/eval.log" 2>&1 &
eval_pid=$!
deadline=$((SECONDS + 60))
while ! grep -q "lane-change shield" "$tmp/eval.log" 2>/dev/null; do
  kill -0 "$eval_pid" 2>/dev/null || { cat "$tmp/eval.log" >&2; fail "eval.sh ended before the kill"; }
  [ $SECONDS -lt $deadline ] || fail "eval.sh did not start the evaluator"; sleep 0.05
done
sleep 0.5
kill -KILL "$(cat "$tmp/eval/logs/stack1/sumo.pid")"
echo "killed the evaluation's SUMO"
wait "$eval_pid" || { tail -30 "$tmp/eval.log" >&2; fail "eval.sh failed after SUMO was killed"; }
# The kill lands mid-episode (that episode is run again) or during a reset (the same episode is reset again).
grep -Eq "re-running the episode|failed during reset" "$tmp/eval.log" || { tail -20 "$tmp/eval.log" >&2; fail "the evaluation saw no bridge failure"; }
grep -q "serving again" "$tmp/eval.log" || fail "the evaluation did not reconnect to its bridge"
rows="$(awk -F, 'NR > 1 && $2 == "faults"' "$tmp/eval/eval_episodes.csv" | wc -l)"
[ "$rows" -eq 8 ] || fail "eval_episodes.csv has $rows episodes of the policy, expected 8"
[ "$(awk -F, 'NR > 1 && $2 == "faults" {print $3}' "$tmp/eval/eval_episodes.csv" | sort -u | wc -l)" -eq 8 ] ||
  fail "an episode is listed twice"
grep -q '^15,faults,8,' "$tmp/eval/eval.csv" || fail "eval.csv does not count 8 episodes"
echo "PASS: train_survives_faults"
