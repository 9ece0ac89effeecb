#!/usr/bin/env bash
# sweep/slurm/local_cluster.sh with real daemons: starts a cluster in a temporary state dir on free ports,
# runs a 2-task job array, requeues a running job (its second run sees the first run's file), stops the
# cluster and checks that none of its daemons is left. Exit 77 (skipped) without root or Slurm.
# Usage: local_cluster_test.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cluster="$root/sweep/slurm/local_cluster.sh"
source "$root/launch_scripts/lib.sh"
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root (the daemons run as root)"; exit 77; }
command -v slurmctld >/dev/null || { echo "SKIP: slurmctld not installed (Debian slurm-wlm)"; exit 77; }

tmp="$(mktemp -d)"
state="$tmp/state"
cleanup() {
  local name pid
  trap '' INT TERM   # a second signal must not cut the stop short
  "$cluster" stop --state-dir "$state" >/dev/null 2>&1 || true
  for name in slurmd slurmctld; do   # a stop that failed must not leave daemons behind
    pid="$(cat "$state/run/$name.pid" 2>/dev/null || true)"
    if [ -n "$pid" ] && grep -qF "$state" "/proc/$pid/cmdline" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null || true; fi
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
fail() {
  echo "FAIL: $*" >&2
  for log in "$state/log/slurmctld.log" "$state/log/slurmd.log"; do
    [ -f "$log" ] && { echo "--- $log:" >&2; tail -n 20 "$log" >&2; }
  done
  exit 1
}
# wait_until TIMEOUT_S WHAT CMD...: waits until CMD succeeds, else fails naming WHAT.
wait_until() {
  local timeout_s="$1" what="$2" start_s=$SECONDS
  shift 2
  until "$@"; do
    [ $((SECONDS - start_s)) -lt "$timeout_s" ] || fail "$what not within ${timeout_s}s"
    sleep 0.2
  done
}
# job_states JOBID: prints the states of the job (all tasks of an array), one a line, finished ones included.
job_states() { squeue -h -j "$1" -t all -o '%T' 2>/dev/null; }
# all_completed JOBID COUNT: true when COUNT tasks of the job are listed and all are COMPLETED.
all_completed() { [ "$(job_states "$1" | grep -c '^COMPLETED$')" -eq "$2" ] && [ "$(job_states "$1" | wc -l)" -eq "$2" ]; }
# lines_in FILE COUNT: true when FILE has at least COUNT lines.
lines_in() { [ -f "$1" ] && [ "$(wc -l <"$1")" -ge "$2" ]; }

ctld_port="$(lc_free_port)"
slurmd_port="$(lc_free_port)"
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port="$(lc_free_port)"; done
ports="$ctld_port,$slurmd_port"

# Bad ports are refused before anything starts.
out="$("$cluster" start --state-dir "$state" --ports 6817 2>&1)" && fail "start accepted --ports 6817"
grep -q -- "--ports needs two different TCP ports" <<<"$out" || fail "unclear error for a bad --ports: $out"

"$cluster" start --state-dir "$state" --ports "$ports" || fail "start failed"
"$cluster" status --state-dir "$state" | grep -q '^up .* idle' || fail "status does not say up and idle"
out="$("$cluster" start --state-dir "$state" --ports "$ports" 2>&1)" || fail "a second start failed: $out"
grep -q "already up" <<<"$out" || fail "a second start did not say the cluster is up: $out"
grep -q "^SlurmctldPort=$ctld_port$" "$state/slurm.conf" || fail "slurm.conf does not use port $ctld_port"

# Another cluster on the same ports is refused, naming the port.
out="$("$cluster" start --state-dir "$tmp/other" --ports "$ports" 2>&1)" && fail "a second cluster started on ports $ports"
grep -q "port $ctld_port (for slurmctld) is already in use" <<<"$out" || fail "unclear error for a port in use: $out"

eval "$("$cluster" env --state-dir "$state")"
[ "$SLURM_CONF" = "$state/slurm.conf" ] || fail "env printed SLURM_CONF=$SLURM_CONF"

# A 2-task array: each task writes its own file.
mkdir -p "$tmp/out"
cat >"$tmp/array_task.sh" <<'EOF'
#!/bin/bash
echo "task $SLURM_ARRAY_TASK_ID of job $SLURM_ARRAY_JOB_ID on $SLURMD_NODENAME" >"$1/task_$SLURM_ARRAY_TASK_ID.txt"
EOF
array_id="$(sbatch --parsable --array=0-1 --cpus-per-task=1 -o "$tmp/out/slurm-%A_%a.out" "$tmp/array_task.sh" "$tmp/out")" ||
  fail "sbatch --array failed"
wait_until 30 "both array tasks COMPLETED" all_completed "$array_id" 2
for task in 0 1; do
  grep -qx "task $task of job $array_id on $(hostname -s)" "$tmp/out/task_$task.txt" ||
    fail "task $task wrote '$(cat "$tmp/out/task_$task.txt" 2>/dev/null)'"
  scontrol show job "${array_id}_$task" | grep -q 'ExitCode=0:0' || fail "task $task did not exit 0"
done

# A job that sleeps on its first run is requeued while running; its second run sees the first run's line.
cat >"$tmp/requeue_job.sh" <<'EOF'
#!/bin/bash
runs="$1/runs.txt"
earlier=0
[ -f "$runs" ] && earlier="$(wc -l <"$runs")"
echo "run with $earlier earlier runs, restart count ${SLURM_RESTART_COUNT:-0}" >>"$runs"
[ "$earlier" -gt 0 ] || sleep 300
EOF
requeue_id="$(sbatch --parsable -o "$tmp/out/requeue-%j.out" "$tmp/requeue_job.sh" "$tmp/out")" || fail "sbatch failed"
wait_until 20 "the first run's line" lines_in "$tmp/out/runs.txt" 1
[ "$(job_states "$requeue_id")" = RUNNING ] || fail "the sleeping job is $(job_states "$requeue_id"), not RUNNING"
scontrol requeue "$requeue_id" || fail "scontrol requeue $requeue_id failed"
wait_until 40 "the second run after requeue" lines_in "$tmp/out/runs.txt" 2
[ "$(sed -n 2p "$tmp/out/runs.txt")" = "run with 1 earlier runs, restart count 1" ] ||
  fail "the second run wrote '$(sed -n 2p "$tmp/out/runs.txt")'"
wait_until 20 "the requeued job COMPLETED" all_completed "$requeue_id" 1
scontrol show job "$requeue_id" | grep -q 'Restarts=1' || fail "scontrol does not count the restart"

# Stop leaves none of the cluster's daemons, ports or job steps; a second stop says so.
ctld_pid="$(cat "$state/run/slurmctld.pid")"
slurmd_pid="$(cat "$state/run/slurmd.pid")"
"$cluster" stop --state-dir "$state" || fail "stop failed"
for pid in "$ctld_pid" "$slurmd_pid"; do
  ! kill -0 "$pid" 2>/dev/null || fail "daemon pid $pid still runs after stop"
done
left="$(pgrep -af -- "$state" || true)"
[ -z "$left" ] || fail "processes of the cluster left after stop: $left"
! lc_port_in_use "$ctld_port" && ! lc_port_in_use "$slurmd_port" || fail "ports $ports still listen after stop"
[ -z "$(find "$state/spool/slurmd" -type s)" ] || fail "job step sockets left: $(find "$state/spool/slurmd" -type s)"
if "$cluster" status --state-dir "$state" >/dev/null; then fail "status says up after stop"; fi
"$cluster" stop --state-dir "$state" 2>&1 | grep -q "not running" || fail "a second stop did not say 'not running'"
echo "PASS"
