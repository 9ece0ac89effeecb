#!/usr/bin/env bash
# Starts, stops and reports a single-node Slurm cluster on this machine (slurmctld + slurmd of Debian's
# slurm-wlm, authenticated by munge). Everything it writes goes into the state directory; clients find the
# cluster through SLURM_CONF (eval "$(sweep/slurm/local_cluster.sh env)"). See sweep/slurm/README.md.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/../../launch_scripts/lib.sh"
source "$here/conf.sh"
source "$here/munge.sh"

usage() {
  cat <<EOF
Usage: sweep/slurm/local_cluster.sh COMMAND [--state-dir DIR] [--ports CTLD_PORT,SLURMD_PORT]
Commands:
  start    starts munged (when none answers), slurmctld and slurmd; waits until the node is idle
  stop     requeues running jobs, then stops what start started (nothing else)
  status   prints the sinfo line; exit 0 when the cluster is up, 1 when it is down
  env      prints 'export SLURM_CONF=...' for Slurm clients (eval "\$(... env)")
Options:
  --state-dir DIR   slurm.conf, spool, logs and pid files (default \$LC_SLURM_DIR, else sweep/slurm/state)
  --ports A,B       slurmctld and slurmd TCP ports (default \$LC_SLURM_PORTS, else 6817,6818); start only
Needs root (start, stop): the daemons run as root (SlurmUser=root).
EOF
}

lcs_stop_reason="local_cluster stop"   # the drain reason stop leaves on the node while it requeues jobs
lcs_node="$(hostname -s)"              # the cluster's only node

# lcs_daemon_pid DIR NAME: prints the pid of this cluster's NAME (slurmctld or slurmd) when it runs, else nothing.
lcs_daemon_pid() {
  local pid
  pid="$(cat "$1/run/$2.pid" 2>/dev/null || true)"
  [[ "$pid" =~ ^[0-9]+$ ]] || return 0
  [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ] || return 0
  tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | grep -qF -- "-f $1/slurm.conf " || return 0
  echo "$pid"
}

# lcs_node_state: prints the node's state flags (scontrol's, e.g. IDLE, IDLE+NOT_RESPONDING, IDLE+DRAIN) and
# drain reason as STATE|REASON (empty when slurmctld does not answer).
lcs_node_state() {
  local state
  state="$(scontrol show node -o "$lcs_node" 2>/dev/null | grep -o ' State=[^ ]*' | head -1 || true)"
  [ -n "$state" ] || return 0
  echo "${state# State=}|$(sinfo -h -N -n "$lcs_node" -o '%E' 2>/dev/null | head -1 || true)"
}

# lcs_show_logs DIR: prints the last lines of the daemons' logs.
lcs_show_logs() {
  local log
  for log in "$1/log/slurmctld.log" "$1/log/slurmd.log"; do
    [ -f "$log" ] || continue
    lc_log "last lines of $log:"
    tail -n 15 "$log" >&2
  done
}

# lcs_require_root: exits naming the problem when not run as root.
lcs_require_root() {
  [ "$(id -u)" -eq 0 ] || lc_die "must run as root: slurmctld and slurmd run as root here (SlurmUser=root) to start jobs"
}

# lcs_require_slurm: exits naming the Debian packages when the Slurm programs are missing.
lcs_require_slurm() {
  local prog
  for prog in slurmctld slurmd sinfo squeue scontrol sbatch; do
    command -v "$prog" >/dev/null ||
      lc_die "$prog not found: install the Debian packages slurm-wlm and munge (launch_scripts/install_deps.sh)"
  done
}

# lcs_parse_ports VALUE: sets ctld_port and slurmd_port from "A,B"; exits naming a bad value.
lcs_parse_ports() {
  local a="${1%%,*}" b="${1#*,}"
  [[ "$1" == *,* ]] && lc_valid_port "$a" && lc_valid_port "$b" && [ "$((10#$a))" != "$((10#$b))" ] ||
    lc_die "--ports needs two different TCP ports as CTLD_PORT,SLURMD_PORT (e.g. 6817,6818), got '$1'"
  ctld_port="$((10#$a))"
  slurmd_port="$((10#$b))"
}

# lcs_wait_idle DIR TIMEOUT_S: waits until the node is idle; resumes it once when it is drained; exits
# (showing the logs) when it drains again, a daemon dies, or time runs out.
lcs_wait_idle() {
  local dir="$1" timeout_s="$2" start_s=$SECONDS line state reason resumed=0
  while true; do
    line="$(lcs_node_state)"
    state="${line%%|*}" reason="${line#*|}"
    case "$state" in
      IDLE) return 0 ;;
      *DRAIN*)
        # The node's state is this cluster's own: a drain left by stop (or from before) is cleared once;
        # a node that drains again (slurmd found a real problem, e.g. too little memory) fails the start.
        [ "$resumed" = 0 ] ||
          lcs_fail_start "$dir" "node $lcs_node is $state (reason: $reason)"
        [ "$reason" = "$lcs_stop_reason" ] || lc_log "resuming node $lcs_node, drained before this start (reason: $reason)"
        scontrol update NodeName="$lcs_node" State=RESUME >/dev/null 2>&1 || true
        resumed=1 ;;
    esac
    [ -n "$(lcs_daemon_pid "$dir" slurmctld)" ] || lcs_fail_start "$dir" "slurmctld exited during start"
    [ -n "$(lcs_daemon_pid "$dir" slurmd)" ] || lcs_fail_start "$dir" "slurmd exited during start"
    [ $((SECONDS - start_s)) -lt "$timeout_s" ] ||
      lcs_fail_start "$dir" "node $lcs_node is not idle after ${timeout_s}s (state: ${state:-slurmctld does not answer} ${reason:+, reason: $reason})"
    sleep 0.2
  done
}

# lcs_fail_start DIR MESSAGE: prints the daemons' logs, stops the cluster, exits naming the problem.
lcs_fail_start() {
  lcs_show_logs "$1"
  lcs_stop_daemons "$1" >/dev/null 2>&1 || true
  lcs_stop_munge "$1" >/dev/null 2>&1 || true
  lc_die "start failed: $2"
}

# lcs_start_daemon DIR NAME PORT: starts slurmctld or slurmd with DIR/slurm.conf; exits (showing the logs)
# when it does not come up.
lcs_start_daemon() {
  local dir="$1" name="$2" port="$3" i
  rm -f "$dir/run/$name.pid"
  "$name" -f "$dir/slurm.conf" >"$dir/log/$name.out" 2>&1 </dev/null 9>&- ||
    lcs_fail_start "$dir" "$name did not start: $(tail -n 3 "$dir/log/$name.out" | tr '\n' ' ')"
  for ((i = 0; i < 100; i++)); do
    [ -n "$(lcs_daemon_pid "$dir" "$name")" ] && lc_port_in_use "$port" && return 0
    sleep 0.1
  done
  lcs_fail_start "$dir" "$name did not listen on port $port within 10s"
}

# lcs_start DIR: starts the cluster (or says it is up).
lcs_start() {
  local dir="$1" ctld_pid slurmd_pid old_ports start_s=$SECONDS
  ctld_pid="$(lcs_daemon_pid "$dir" slurmctld)"
  slurmd_pid="$(lcs_daemon_pid "$dir" slurmd)"
  if [ -n "$ctld_pid$slurmd_pid" ]; then
    # Part or all of it runs: keep its slurm.conf (the daemons read it) and its ports.
    old_ports="$(lcs_conf_value "$dir" SlurmctldPort),$(lcs_conf_value "$dir" SlurmdPort)"
    [ -z "$ports_given" ] || [ "$ports_given" = "$old_ports" ] ||
      lc_die "the cluster in $dir already runs on ports $old_ports; stop it first to change ports"
    lcs_parse_ports "$old_ports"
    if [ -n "$ctld_pid" ] && [ -n "$slurmd_pid" ] && [ -n "$(lcs_node_state)" ]; then
      lc_log "already up (slurmctld pid $ctld_pid, slurmd pid $slurmd_pid, ports $old_ports): $(sinfo -h | head -1)"
      return 0
    fi
  fi
  local name port pid
  for name in slurmctld slurmd; do
    if [ "$name" = slurmctld ]; then port="$ctld_port" pid="$ctld_pid"; else port="$slurmd_port" pid="$slurmd_pid"; fi
    if [ -z "$pid" ] && lc_port_in_use "$port"; then
      lc_die "port $port (for $name) is already in use by $(lc_port_user "$port"); choose others with --ports or LC_SLURM_PORTS, or stop that process"
    fi
  done
  lcs_ensure_munge "$dir"
  [ -n "$ctld_pid$slurmd_pid" ] || lcs_write_conf "$dir" "$ctld_port" "$slurmd_port"
  [ -n "$ctld_pid" ] || lcs_start_daemon "$dir" slurmctld "$ctld_port"
  [ -n "$slurmd_pid" ] || lcs_start_daemon "$dir" slurmd "$slurmd_port"
  lcs_wait_idle "$dir" 20
  lc_log "up in $((SECONDS - start_s))s (ports $ctld_port,$slurmd_port, state dir $dir): $(sinfo -h | head -1)"
}

# lcs_running_steps DIR: prints the job steps slurmd still runs (their sockets in the slurmd spool directory).
lcs_running_steps() {
  find "$1/spool/slurmd" -maxdepth 1 -type s -name "${lcs_node}_*" -printf '%f\n' 2>/dev/null || true
}

# lcs_requeue_jobs DIR: drains the node, requeues running jobs (SIGTERM, KillWait s to finish; jobs that
# cannot be requeued are cancelled) and waits until none runs, so that no job outlives slurmd.
lcs_requeue_jobs() {
  local dir="$1" ids id kill_wait_s start_s=$SECONDS
  [ -n "$(lcs_node_state)" ] || return 0
  scontrol update NodeName="$lcs_node" State=DRAIN Reason="$lcs_stop_reason" >/dev/null 2>&1 || true
  ids="$(squeue -h -t RUNNING,SUSPENDED,CONFIGURING -o '%i' 2>/dev/null || true)"
  for id in $ids; do
    scontrol requeue "$id" >/dev/null 2>&1 || scancel "$id" >/dev/null 2>&1 || true
  done
  [ -z "$ids" ] || lc_log "requeued the running jobs $(echo "$ids" | tr "\n" " ") (they run again on the next start)"
  kill_wait_s="$(lcs_conf_value "$dir" KillWait)"
  while [ -n "$(squeue -h -t RUNNING,SUSPENDED,CONFIGURING,COMPLETING -o '%i' 2>/dev/null || true)" ] ||
        [ -n "$(lcs_running_steps "$dir")" ]; do
    if [ $((SECONDS - start_s)) -gt $((${kill_wait_s:-30} + 15)) ]; then
      lc_log "warning: jobs still running after $((SECONDS - start_s))s: $(lcs_running_steps "$dir" | tr '\n' ' ')"
      return 0
    fi
    sleep 0.2
  done
}

# lcs_stop_daemons DIR: stops this cluster's slurmd, then its slurmctld (SIGTERM, then SIGKILL after 10 s).
lcs_stop_daemons() {
  local dir="$1" name pid
  for name in slurmd slurmctld; do
    pid="$(lcs_daemon_pid "$dir" "$name")"
    [ -n "$pid" ] || continue
    lc_stop_pid "$pid" 10
    lc_log "stopped $name (pid $pid)"
  done
}

# lcs_stop DIR: stops what start started; says so when nothing runs.
lcs_stop() {
  local dir="$1" start_s=$SECONDS
  if [ -z "$(lcs_daemon_pid "$dir" slurmctld)$(lcs_daemon_pid "$dir" slurmd)" ]; then
    lcs_stop_munge "$dir"
    lc_log "not running (state dir $dir)"
    return 0
  fi
  [ -z "$(lcs_daemon_pid "$dir" slurmd)" ] || lcs_requeue_jobs "$dir"
  lcs_stop_daemons "$dir"
  lcs_stop_munge "$dir"
  lc_log "stopped in $((SECONDS - start_s))s (state dir $dir)"
}

# lcs_status DIR: prints whether the cluster is up; exit 0 up, 1 down.
lcs_status() {
  local dir="$1" ctld_pid slurmd_pid
  ctld_pid="$(lcs_daemon_pid "$dir" slurmctld)"
  slurmd_pid="$(lcs_daemon_pid "$dir" slurmd)"
  if [ -n "$ctld_pid" ] && [ -n "$slurmd_pid" ] && [ -n "$(lcs_node_state)" ]; then
    echo "up (slurmctld pid $ctld_pid, slurmd pid $slurmd_pid, SLURM_CONF=$dir/slurm.conf): $(sinfo -h | head -1)"
    return 0
  fi
  echo "down (state dir $dir: slurmctld ${ctld_pid:-not running}, slurmd ${slurmd_pid:-not running})"
  return 1
}

[ $# -ge 1 ] || { usage >&2; exit 2; }
command="$1"
shift
state_dir="${LC_SLURM_DIR:-$here/state}"
ports_given=""
while [ $# -gt 0 ]; do
  case "$1" in
    --state-dir) lc_require_value "$@"; state_dir="$2"; shift 2 ;;
    --ports) lc_require_value "$@"; ports_given="$2"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) lc_die "unknown option '$1' (see --help)" ;;
  esac
done
ports_given="${ports_given:-${LC_SLURM_PORTS:-}}"
lcs_parse_ports "${ports_given:-6817,6818}"
case "$command" in
  start | stop) ;;
  status | env) [ -d "$state_dir" ] || { [ "$command" = status ] && echo "down (no state dir $state_dir)"; [ "$command" = env ] && lc_die "no cluster in $state_dir: run 'sweep/slurm/local_cluster.sh start' first"; exit 1; } ;;
  -h | --help) usage; exit 0 ;;
  *) lc_die "unknown command '$command' (start, stop, status or env; see --help)" ;;
esac
mkdir -p "$state_dir"
state_dir="$(cd "$state_dir" && pwd)"
export SLURM_CONF="$state_dir/slurm.conf"
case "$command" in
  start | stop)
    lcs_require_root
    lcs_require_slurm
    exec 9>"$state_dir/lock"
    flock -w 120 9 || lc_die "another start or stop of $state_dir did not finish within 120s"
    "lcs_$command" "$state_dir" ;;
  status) lcs_status "$state_dir" ;;
  env)
    [ -f "$SLURM_CONF" ] || lc_die "no cluster in $state_dir: run 'sweep/slurm/local_cluster.sh start' first"
    printf 'export SLURM_CONF=%q\n' "$SLURM_CONF" ;;
esac
