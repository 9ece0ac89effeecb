#!/usr/bin/env bash
# `agent train` killed with SIGKILL while it writes a checkpoint (real SUMO + traci_bridge through
# launch_scripts/train.sh): the half-written file never replaces checkpoints/latest.ckpt, the resume starts
# from the last complete checkpoint with its whole replay buffer, and the run finishes its step budget.
# Usage: checkpoint_sigkill.sh BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
train_pid=""
at_exit 'stop "$train_pid"'  # a failed check leaves no training running
run="$tmp/runs/ckkill"
ckpt="$run/checkpoints/latest.ckpt"
# Default-size networks (a ~3.5 MB checkpoint plus the buffer) and a checkpoint every 100 steps.
opts=(--set agent.learning_starts=200 --set agent.batch_size=64 --set agent.buffer_capacity=100000
      --set train.log_every_steps=100 --set train.checkpoint_every_steps=100 --set env.time_limit_s=30)

# Starts train.sh in the background (new run, or --resume); sets train_pid.
start_training() {
  if [ "$1" = new ]; then
    "$root/launch_scripts/train.sh" --runs-dir "$tmp/runs" --run-name ckkill --total-steps 1500 "${opts[@]}" \
      >"$tmp/train_$2.log" 2>&1 &
  else
    "$root/launch_scripts/train.sh" --resume "$run" >"$tmp/train_$2.log" 2>&1 &
  fi
  train_pid=$!
}

# Waits for a checkpoint write in progress (latest.ckpt.tmp present) and SIGKILLs the agent right then.
# Returns 0 when the kill landed mid-write (the .tmp file is still there afterwards).
kill_during_write() {
  local agent_pid="" deadline=$((SECONDS + 120))
  while [ -z "$agent_pid" ]; do
    agent_pid="$(pgrep -P "$train_pid" -f -- "bin/agent train" | head -1 || true)"  # train.sh's own agent
    [ $SECONDS -lt $deadline ] || fail "agent train did not start (see $tmp/train_*.log)"
    kill -0 "$train_pid" 2>/dev/null || { cat "$tmp"/train_*.log >&2; fail "train.sh ended before the kill"; }
  done
  # Let the first checkpoint land, so that there is a complete one to go back to.
  while [ ! -s "$ckpt" ]; do
    [ $SECONDS -lt $deadline ] || fail "no checkpoint appeared within 120 s"
    sleep 0.01
  done
  while [ ! -s "$ckpt.tmp" ]; do
    kill -0 "$agent_pid" 2>/dev/null || fail "agent train ended before a checkpoint write could be interrupted"
  done
  kill -KILL "$agent_pid"
  wait "$train_pid" 2>/dev/null || true
  [ -e "$ckpt.tmp" ]
}

start_training new 0
hit=0
for attempt in 1 2 3 4 5; do
  if kill_during_write; then hit=1; break; fi
  start_training resume "$attempt"
done
[ "$hit" = 1 ] || fail "5 kills all missed the checkpoint write"
echo "killed agent train in the middle of writing $ckpt.tmp ($(stat -c %s "$ckpt.tmp") bytes so far)"

# The checkpoint under the name a resume reads is complete and loads.
"$build_dir/bin/agent" export --checkpoint "$ckpt" --out "$tmp/check.lcp" >/dev/null || fail "latest.ckpt does not load after the kill"

start_training resume final
wait "$train_pid" || { cat "$tmp/train_final.log" >&2; fail "the resumed run failed"; }
[ ! -e "$ckpt.tmp" ] || fail "the half-written file is still there after the resume"
grep -q "removing .*latest.ckpt.tmp: a checkpoint write that did not finish" "$run/train.log" || fail "train.log does not report the partial write"
line="$(grep 'resumed .* at env step' "$run/train.log" | tail -1)"
step="$(sed -E 's/.* at env step ([0-9]+),.*/\1/' <<<"$line")"
buffer="$(sed -E 's/.*replay buffer ([0-9]+) transitions.*/\1/' <<<"$line")"
echo "last resume: $line"
# Every step up to the checkpoint left one transition, and the buffer is far from full: all of them are back.
[ "$step" -gt 0 ] && [ "$buffer" -eq "$step" ] || fail "resumed at step $step with $buffer transitions, not the full buffer"
[ "$(tail -1 "$run/progress.csv" | cut -d, -f1)" -eq 1500 ] || fail "the resumed run did not reach 1500 steps"
# No step is logged twice: the rows written after the checkpoint by the killed run were dropped.
dups="$(tail -n +2 "$run/progress.csv" | cut -d, -f1 | sort | uniq -d | wc -l)"
[ "$dups" -eq 0 ] || fail "progress.csv repeats $dups steps"
# The run's folder names the kernels it trained with, and every start and resume of it ran them.
kernels="$(cat "$run/blas_kernels.txt")"
[ -n "$kernels" ] || fail "no blas_kernels.txt in the run folder"
ran="$(grep -o 'OpenBLAS kernels [A-Za-z0-9]*' "$run/train.log" | sort -u)"
[ "$ran" = "OpenBLAS kernels $kernels" ] || fail "blas_kernels.txt says $kernels, train.log: $ran"
echo "PASS: checkpoint_sigkill"
