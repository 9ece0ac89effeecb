#!/usr/bin/env bash
# Hangs during a real run (launch_scripts/train.sh, one supervised SUMO + traci_bridge stack): SUMO, or the
# bridge, stopped with SIGSTOP mid-training and never resumed. The supervisors must notice (the bridge's
# heartbeat stops, or it reports a TraCI call SUMO leaves unanswered), kill the hung process and restart it
# on its port; the run must then finish its step budget on its own, the episode cut short logged as
# interrupted in episodes.csv, and the supervisor log must say what hung, for how long, and what it did.
# The hang thresholds are set small (2 s; LC_BRIDGE_HANG_TIMEOUT_S, LC_SUMO_CALL_LIMIT_S, LC_SUMO_LOAD_LIMIT_S
# given in the environment are kept) so that each run takes well under a minute.
# Usage: train_survives_hangs.sh BUILD_DIR sumo|bridge
set -euo pipefail
build_dir="$1"
which="$2"
case "$which" in sumo|bridge) ;; *) echo "usage: $0 BUILD_DIR sumo|bridge" >&2; exit 2 ;; esac
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export LC_BUILD_DIR="$build_dir" LC_BLAS_CORE=keep SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
# Small hang thresholds (the defaults are 5, 5 and 30 s); set in the environment, they are kept.
export LC_BRIDGE_HANG_TIMEOUT_S="${LC_BRIDGE_HANG_TIMEOUT_S:-2}" LC_SUMO_CALL_LIMIT_S="${LC_SUMO_CALL_LIMIT_S:-2}"
export LC_SUMO_LOAD_LIMIT_S="${LC_SUMO_LOAD_LIMIT_S:-4}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/lc_$(basename "$0" .sh)_${which}_XXXXXX")"
train_pid=""
stopped=()   # every process this test stopped (pids)
# On any exit: stop train.sh (its exit trap stops the stacks; their supervisors SIGKILL a stopped process
# after a grace).
cleanup() {
  if [ -n "$train_pid" ] && kill -0 "$train_pid" 2>/dev/null; then
    kill -TERM "$train_pid" 2>/dev/null || true
    wait "$train_pid" 2>/dev/null || true
  fi
  [ -n "${KEEP_TMP:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
run="$tmp/runs/hangs_$which"
stack="$run/stack1"
total=6000
small=(--set connection.retry_initial_s=0.1 --set connection.retry_max_s=0.5
       --set agent.learning_starts=300 --set agent.batch_size=32 --set agent.buffer_capacity=20000
       --set "agent.actor_hidden=[32, 32]" --set "agent.critic_hidden=[32, 32]"
       --set train.log_every_steps=100 --set train.checkpoint_every_steps=1000 --set env.time_limit_s=60)

now_s() { date +%s.%N; }
# The last step in progress.csv (0 before the first row).
last_step() { tail -n +2 "$run/progress.csv" 2>/dev/null | tail -1 | cut -d, -f1 | grep -E '^[0-9]+$' || echo 0; }
# Waits until progress.csv passes step $1 (train.sh must still run).
wait_step() {
  local deadline=$((SECONDS + 120))
  while [ "$(last_step)" -lt "$1" ]; do
    kill -0 "$train_pid" 2>/dev/null || { tail -20 "$tmp/train.log" >&2; fail "train.sh ended before step $1"; }
    [ $SECONDS -lt $deadline ] || fail "training did not reach step $1 within 120 s"
    sleep 0.1
  done
}
# Count of train.log lines matching $1.
count_log() { grep -c -- "$1" "$run/train.log" 2>/dev/null || true; }
# Waits until train.log holds $2 lines matching $1 (train.sh must still run).
wait_log() {
  local deadline=$((SECONDS + 60))
  while [ "$(count_log "$1")" -lt "$2" ]; do
    kill -0 "$train_pid" 2>/dev/null || { tail -20 "$run/train.log" >&2; fail "train.sh ended before train.log had '$1' (x$2)"; }
    [ $SECONDS -lt $deadline ] || { tail -20 "$run/train.log" >&2; cat "$stack/supervisor.log" >&2; fail "train.log has no '$1' (x$2) within 60 s"; }
    sleep 0.05
  done
}

"$root/launch_scripts/train.sh" --algorithm pasac --bridges 1 --runs-dir "$tmp/runs" --run-name "hangs_$which" \
  --total-steps "$total" "${small[@]}" >"$tmp/train.log" 2>&1 &
train_pid=$!

# A stop that lands in a reset (the load and its first step are about a third of an episode's time here)
# interrupts no episode: stop again, the newly started process, until one lands mid-episode.
wait_step 1000
for attempt in 1 2 3 4 5; do
  target="$(cat "$stack/$which.pid")"
  failures_before="$(count_log "failed during")"
  kill -STOP "$target"
  stopped+=("$target")
  stop_at="$(now_s)"
  echo "stopped $which (pid $target) with SIGSTOP at step $(last_step)"
  wait_log "failed during" $((failures_before + 1))
  noticed_at="$(now_s)"
  wait_log "serving again" $((failures_before + 1))
  back_at="$(now_s)"
  echo "$(awk -v a="$stop_at" -v b="$noticed_at" -v c="$back_at" 'BEGIN { printf "the trainer saw the failure %.1f s after the stop and was stepping again %.1f s after it", b - a, c - a }')"
  grep "failed during" "$run/train.log" | tail -1 | sed 's/^/  /'
  grep "serving again" "$run/train.log" | tail -1 | sed 's/^/  /'
  if [ "$(count_log "failed during step")" -gt 0 ]; then break; fi
  echo "the stop landed in a reset; again"
  wait_step $(($(last_step) + 300))
done
[ "$(count_log "failed during step")" -gt 0 ] || fail "no stop landed mid-episode in 5 attempts"

wait "$train_pid" || { tail -30 "$tmp/train.log" >&2; fail "train.sh failed after the hang"; }
train_pid=""
[ "$(last_step)" -eq "$total" ] || fail "the run stopped at step $(last_step), not $total"
grep -q "done after $total env steps" "$run/train.log" || fail "train.log does not end with done"

# Every stopped process was killed (never resumed): none of their pids is a stopped process any more.
for p in "${stopped[@]}"; do
  state="$(sed 's/.*) \([A-Za-z]\).*/\1/' "/proc/$p/stat" 2>/dev/null || true)"
  [ "$state" != T ] || fail "the stopped $which (pid $p) is still there"
done
log="$stack/supervisor.log"
if [ "$which" = sumo ]; then
  name=sumo
  grep -Eq "\[supervise sumo\] sumo \(pid $target\) on port [0-9]+ hung: its client \(pid [0-9]+\) has waited [0-9.]+ s for its reply to \".*\" \(limit [0-9.]+ s\); killing its process group $target \(SIGKILL\)" "$log" ||
    { cat "$log" >&2; fail "supervisor.log does not say that SUMO (pid $target) hung and was killed"; }
else
  name=traci_bridge
  grep -Eq "\[supervise traci_bridge\] traci_bridge \(pid $target\) on port [0-9]+ hung: no heartbeat in .*bridge.heartbeat for [0-9.]+ s \(limit --heartbeat-timeout-s $LC_BRIDGE_HANG_TIMEOUT_S; the last one said: .*\); killing its process group $target \(SIGKILL\)" "$log" ||
    { cat "$log" >&2; fail "supervisor.log does not say that the bridge (pid $target) hung and was killed"; }
fi
grep -Eq "$name \(pid $target\) on port [0-9]+ died: killed by signal 9 \(SIGKILL\) by the supervisor \(hung for [0-9.]+ s\)" "$log" ||
  { cat "$log" >&2; fail "supervisor.log does not say the hung $name was killed by the supervisor"; }
grep -Eq "restarted $name \(pid [0-9]+\), listening on port" "$log" || { cat "$log" >&2; fail "supervisor.log does not say $name was restarted"; }
grep "hung" "$log" | sed 's/^/  /'

# The episodes cut short mid-step are logged as interrupted, and none as a collision.
during_step="$(count_log "failed during step")"
interrupted="$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["interrupted"] == 1' "$run/episodes.csv" | wc -l)"
[ "$interrupted" -eq "$during_step" ] ||
  fail "episodes.csv marks $interrupted episodes interrupted for $during_step failures during a step"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["interrupted"] == 1 && $col["collided"] == 1 { exit 1 }' \
  "$run/episodes.csv" || fail "an interrupted episode is logged as a collision"
echo "episodes interrupted: $interrupted; stops: ${#stopped[@]}"
echo "PASS: train_survives_hangs $which"
