#!/usr/bin/env bash
# Keeps one process (SUMO or traci_bridge) running: starts it, and when it dies restarts it with the same
# command (so on the same port), logging what died, when, how and that it was restarted. A child that stops
# answering without dying (a hang, e.g. SIGSTOP) is found by heartbeats, killed and restarted the same way.
# Stops it on exit, Ctrl-C or SIGTERM. Usage:
#   launch_scripts/supervise.sh --name NAME [--port PORT] [--log FILE] [--supervisor-log FILE] [--pid-file FILE]
#                               [--max-restarts-per-min 6] [--backoff-s 0.5] [--backoff-max-s 5]
#                               [--start-timeout-s 60] [--heartbeat-file FILE] [--client-heartbeat-file FILE]
#                               [--heartbeat-timeout-s 5] [--check-interval-s 0.5] -- COMMAND [ARGS...]
#   --port       the TCP port COMMAND listens on: waited for after every start and named in the log
#   --log        COMMAND's output, appended (a header line per start); default: the console
#   --supervisor-log  where the supervisor's own lines go too (appended); they always go to stderr
#   --pid-file   rewritten with the running child's pid after every start
#   --heartbeat-file  COMMAND rewrites FILE as it runs (traci_bridge --heartbeat-file): a child that has not
#                rewritten it for --heartbeat-timeout-s (--start-timeout-s before its first one) is hung
#   --client-heartbeat-file  FILE is the heartbeat of COMMAND's TraCI client (SUMO's bridge): COMMAND is hung
#                when that heartbeat, fresh, reports a call to it unanswered, or a connection to it refused,
#                for longer than the limit the heartbeat gives, and the call began after COMMAND started
#   --check-interval-s  how often heartbeats are read, s
# A hung child is killed with SIGKILL (its process group: COMMAND runs in a session of its own) and restarted.
# Restarts wait --backoff-s, doubling per quick death (a run under 30 s) up to --backoff-max-s. More than
# --max-restarts-per-min restarts within 60 s, or a first start that dies before it listened (within
# --start-timeout-s), end the supervisor with exit status 1 and a message saying so.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

name=""
port=""
log=""
sup_log=""
pid_file=""
max_restarts=6
backoff_s=0.5
backoff_max_s=5
start_timeout_s=60
heartbeat_file=""
client_heartbeat_file=""
heartbeat_timeout_s=5
check_interval_s=0.5
stable_run_s=30   # a child that ran at least this long resets the backoff, s

while [ $# -gt 0 ]; do
  case "$1" in
    --name) lc_require_value "$@"; name="$2"; shift ;;
    --port) lc_require_value "$@"; port="$2"; shift ;;
    --log) lc_require_value "$@"; log="$2"; shift ;;
    --supervisor-log) lc_require_value "$@"; sup_log="$2"; shift ;;
    --pid-file) lc_require_value "$@"; pid_file="$2"; shift ;;
    --max-restarts-per-min) lc_require_value "$@"; max_restarts="$2"; shift ;;
    --backoff-s) lc_require_value "$@"; backoff_s="$2"; shift ;;
    --backoff-max-s) lc_require_value "$@"; backoff_max_s="$2"; shift ;;
    --start-timeout-s) lc_require_value "$@"; start_timeout_s="$2"; shift ;;
    --heartbeat-file) lc_require_value "$@"; heartbeat_file="$2"; shift ;;
    --client-heartbeat-file) lc_require_value "$@"; client_heartbeat_file="$2"; shift ;;
    --heartbeat-timeout-s) lc_require_value "$@"; heartbeat_timeout_s="$2"; shift ;;
    --check-interval-s) lc_require_value "$@"; check_interval_s="$2"; shift ;;
    --) shift; break ;;
    -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
    *) lc_die "unknown argument $1 (see --help; the command to supervise goes after --)" ;;
  esac
  shift
done
[ $# -gt 0 ] || lc_die "no command to supervise: give it after -- (see --help)"
[ -n "$name" ] || name="$(basename "$1")"
[ -z "$port" ] || lc_valid_port "$port" || lc_die "--port must be a TCP port 1..65535, got '$port'"
[[ "$max_restarts" =~ ^[1-9][0-9]*$ ]] || lc_die "--max-restarts-per-min must be a whole number >= 1, got '$max_restarts'"
for v in backoff_s backoff_max_s start_timeout_s heartbeat_timeout_s check_interval_s; do
  [[ "${!v}" =~ ^[0-9]+(\.[0-9]+)?$ ]] || lc_die "--${v//_/-} must be a number of seconds, got '${!v}'"
done
command -v "$1" >/dev/null || lc_die "$1 not found (is it installed / built? see launch_scripts/install_deps.sh)"
cmd=("$@")
hang_checks=0
if [ -n "$heartbeat_file$client_heartbeat_file" ]; then
  hang_checks=1
  [ "${BASH_VERSINFO[0]}" -gt 5 ] || { [ "${BASH_VERSINFO[0]}" -eq 5 ] && [ "${BASH_VERSINFO[1]}" -ge 1 ]; } ||
    lc_die "--heartbeat-file and --client-heartbeat-file need bash 5.1 or newer (wait -n -p), this is $BASH_VERSION"
  [ -r /proc/uptime ] || lc_die "--heartbeat-file and --client-heartbeat-file need /proc/uptime (Linux)"
fi
# COMMAND runs in a session (and process group) of its own, so that a hung one is killed with all it started.
launcher=()
if command -v setsid >/dev/null; then launcher=(setsid); fi

# sup_say MESSAGE...: one time-stamped line to stderr and the supervisor log.
sup_say() {
  local line
  line="$(date '+%Y-%m-%d %H:%M:%S') [supervise $name] $*"
  echo "$line" >&2
  if [ -n "$sup_log" ]; then echo "$line" >>"$sup_log"; fi
}
# now_ms: wall-clock milliseconds.
now_ms() { local us="${EPOCHREALTIME/[.,]/}"; echo $((10#$us / 1000)); }
# ms_to_s MS: "1.500".
ms_to_s() { printf '%d.%03d' $(($1 / 1000)) $(($1 % 1000)); }
# s_to_ms S: seconds (decimal) to whole milliseconds.
s_to_ms() { awk -v s="$1" 'BEGIN { printf "%d", s * 1000 + 0.5 }'; }
# describe_status STATUS: "exited with status N" or "killed by signal N (NAME)".
describe_status() {
  local s="$1" sig
  if [ "$s" -gt 128 ] && sig="$(kill -l $(($1 - 128)) 2>/dev/null)"; then
    echo "killed by signal $(($1 - 128)) (SIG$sig)"
  else
    echo "exited with status $s"
  fi
}
# mono_now: sets mono to milliseconds since boot (/proc/uptime: immune to wall-clock steps; no fork).
mono_now() {
  local up
  read -r up _ </proc/uptime
  mono=$((10#${up/./} * 10))
}
# hb_read FILE: parses a heartbeat line (traci_bridge/server/heartbeat.hpp) into hb_pid, hb_seq, hb_phase,
# hb_phase_ms, hb_limit_ms, hb_what; false when FILE is missing or holds no heartbeat.
hb_read() {
  local line=""
  [ -f "$1" ] || return 1
  IFS= read -r line 2>/dev/null <"$1" || [ -n "$line" ] || return 1
  [[ "$line" =~ ^pid=([0-9]+)\ seq=([0-9]+)\ phase=([a-z_]+)\ phase_ms=([0-9]+)\ limit_ms=([0-9]+)\ what=(.*)$ ]] || return 1
  hb_pid="${BASH_REMATCH[1]}" hb_seq="${BASH_REMATCH[2]}" hb_phase="${BASH_REMATCH[3]}"
  hb_phase_ms="${BASH_REMATCH[4]}" hb_limit_ms="${BASH_REMATCH[5]}" hb_what="${BASH_REMATCH[6]}"
}
# check_own_heartbeat: true (hang_reason, hung_ms set) when the child has not rewritten --heartbeat-file for
# --heartbeat-timeout-s (--start-timeout-s, if longer, before its first heartbeat).
check_own_heartbeat() {
  [ -n "$heartbeat_file" ] || return 1
  if hb_read "$heartbeat_file" && [ "$hb_pid" = "$pid" ] && [ "$hb_seq" != "$own_seq" ]; then
    own_seq="$hb_seq" own_change="$mono" own_phase="$hb_phase" own_phase_ms="$hb_phase_ms" own_what="$hb_what"
  fi
  local silent=$((mono - own_change)) limit="$heartbeat_timeout_ms"
  if [ -z "$own_seq" ] && [ "$start_timeout_ms" -gt "$limit" ]; then limit="$start_timeout_ms"; fi
  [ "$silent" -gt "$limit" ] || return 1
  hung_ms="$silent"
  if [ -n "$own_seq" ]; then
    hang_reason="no heartbeat in $heartbeat_file for $(ms_to_s "$silent") s (limit --heartbeat-timeout-s $heartbeat_timeout_s; the last one said: phase $own_phase for $(ms_to_s "$own_phase_ms") s${own_what:+: $own_what})"
  else
    hang_reason="no heartbeat in $heartbeat_file in the $(ms_to_s "$silent") s since it started (limit $(ms_to_s "$limit") s)"
  fi
}
# check_client_heartbeat: true (hang_reason, hung_ms set) when the fresh heartbeat of the child's client
# reports a call to the child, or connection attempts to it, lasting past their limit and begun after the
# child started.
check_client_heartbeat() {
  [ -n "$client_heartbeat_file" ] || return 1
  hb_read "$client_heartbeat_file" || return 1
  if [ "$hb_pid:$hb_seq" != "$client_key" ]; then client_key="$hb_pid:$hb_seq" client_change="$mono"; fi
  # A client that stopped beating is not judging anything now (its own supervisor sees to it).
  [ $((mono - client_change)) -le "$heartbeat_timeout_ms" ] || return 1
  [ "$hb_limit_ms" -gt 0 ] && [ "$hb_phase_ms" -gt "$hb_limit_ms" ] || return 1
  [ "$hb_phase_ms" -lt $((mono - started_mono)) ] || return 1
  case "$hb_phase" in
    sumo_call) hang_reason="its client (pid $hb_pid) has waited $(ms_to_s "$hb_phase_ms") s for its reply to \"$hb_what\" (limit $(ms_to_s "$hb_limit_ms") s)" ;;
    waiting_for_sumo) hang_reason="it has refused its client (pid $hb_pid) for $(ms_to_s "$hb_phase_ms") s while running (limit $(ms_to_s "$hb_limit_ms") s; $hb_what)" ;;
    *) return 1 ;;
  esac
  hung_ms="$hb_phase_ms"
}
# kill_hung: SIGKILL to the child's process group (the child alone if it leads none); sets killed_what.
kill_hung() {
  local stat pgid=""
  if read -r stat 2>/dev/null <"/proc/$pid/stat"; then
    stat="${stat##*) }"
    read -r _ _ pgid _ <<<"$stat"
  fi
  if [ "$pgid" = "$pid" ]; then
    killed_what="its process group $pid"
    kill -KILL -- "-$pid" 2>/dev/null || true
  else
    killed_what="it"
    kill -KILL "$pid" 2>/dev/null || true
  fi
}
# pause_s S: sleeps, interruptible by SIGTERM/SIGINT (a foreground sleep would delay the trap).
pause_s() {
  sleep "$1" &
  lc_started_pids=("$!")
  wait "$!" || true
  lc_started_pids=()
}

if [ -n "$log" ]; then mkdir -p "$(dirname "$log")"; fi
if [ -n "$sup_log" ]; then mkdir -p "$(dirname "$sup_log")"; fi
backoff_ms="$(s_to_ms "$backoff_s")"
heartbeat_timeout_ms="$(s_to_ms "$heartbeat_timeout_s")"
start_timeout_ms="$(s_to_ms "$start_timeout_s")"
backoff_max_ms="$(s_to_ms "$backoff_max_s")"
delay_ms="$backoff_ms"
restart_times=()   # ms timestamps of the restarts within the last minute
starts=0
where="${port:+ on port $port}"

while :; do
  starts=$((starts + 1))
  if [ -n "$log" ]; then
    echo "---- $(date '+%Y-%m-%d %H:%M:%S') [supervise $name] start $starts: ${cmd[*]}" >>"$log"
    "${launcher[@]}" "${cmd[@]}" >>"$log" 2>&1 &
  else
    "${launcher[@]}" "${cmd[@]}" &
  fi
  pid=$!
  lc_started_pids=("$pid")
  if [ -n "$pid_file" ]; then echo "$pid" >"$pid_file"; fi
  started_ms="$(now_ms)"
  mono_now
  started_mono="$mono" own_seq="" own_change="$mono" own_phase="" own_phase_ms=0 own_what="" client_key="" client_change=0 last_check_mono="$mono"
  listening=1
  if [ -n "$port" ]; then
    listening=0
    deadline_ms=$((started_ms + $(s_to_ms "$start_timeout_s")))
    while kill -0 "$pid" 2>/dev/null; do
      if lc_port_served "$port"; then listening=1; break; fi
      if [ "$(now_ms)" -gt "$deadline_ms" ]; then
        sup_say "warning: $name (pid $pid) does not listen on port $port after ${start_timeout_s} s; still watching it"
        break
      fi
      sleep 0.05
    done
  fi
  verb=started
  if [ "$starts" -gt 1 ]; then verb=restarted; fi
  if kill -0 "$pid" 2>/dev/null; then
    if [ "$listening" = 1 ]; then
      sup_say "$verb $name (pid $pid)${port:+, listening on port $port}"
    else
      sup_say "$verb $name (pid $pid), not listening on port $port yet"
    fi
  elif [ "$starts" -gt 1 ]; then
    sup_say "$verb $name (pid $pid), but it ended before listening${where}"
  fi
  status=0
  hung_ms=""
  if [ "$hang_checks" = 0 ]; then
    wait "$pid" 2>/dev/null || status=$?  # (2>: no "Killed" job notice from bash; the line below says it)
  else
    # Wakes up when the child ends or every --check-interval-s to read the heartbeats.
    while :; do
      sleep "$check_interval_s" &
      sleeper=$!
      lc_started_pids=("$pid" "$sleeper")
      ended="" st=0
      wait -n -p ended "$pid" "$sleeper" 2>/dev/null || st=$?
      if [ "$ended" != "$sleeper" ]; then
        kill "$sleeper" 2>/dev/null || true
        wait "$sleeper" 2>/dev/null || true
        if [ "$ended" = "$pid" ]; then status="$st"; else wait "$pid" 2>/dev/null || status=$?; fi
        break
      fi
      mono_now
      # A supervisor that did not run for longer than the timeout (the machine suspended, the supervisor
      # stopped or starved) cannot tell how long the child was silent: its clock starts again, and the
      # client's heartbeat counts as fresh only once it changes again.
      if [ $((mono - last_check_mono)) -gt "$heartbeat_timeout_ms" ]; then
        own_change="$mono" client_change=0
      fi
      last_check_mono="$mono"
      if check_own_heartbeat || check_client_heartbeat; then
        kill_hung
        sup_say "$name (pid $pid)${where} hung: $hang_reason; killing $killed_what (SIGKILL)"
        wait "$pid" 2>/dev/null || status=$?
        break
      fi
    done
  fi
  lc_started_pids=()
  ran_ms=$(($(now_ms) - started_ms))
  how="$(describe_status "$status")"
  if [ -n "$hung_ms" ]; then how="$how by the supervisor (hung for $(ms_to_s "$hung_ms") s)"; fi
  if [ "$starts" -eq 1 ] && [ "$listening" = 0 ] && [ -z "$hung_ms" ] && [ "$ran_ms" -lt "$start_timeout_ms" ]; then
    if [ -n "$log" ]; then
      sup_say "last lines of $log:"
      tail -n 5 "$log" >&2
    fi
    sup_say "error: $name $how before it listened${where}: not restarting a command that cannot start (${log:+see $log; }fix the command or free the port)"
    exit 1
  fi
  # Restarts within the last 60 s, this one included.
  now="$(now_ms)"
  recent=()
  for t in "${restart_times[@]}"; do
    if [ $((now - t)) -lt 60000 ]; then recent+=("$t"); fi
  done
  restart_times=("${recent[@]}" "$now")
  if [ "${#restart_times[@]}" -gt "$max_restarts" ]; then
    sup_say "$name (pid $pid)${where} died: $how after $(ms_to_s "$ran_ms") s"
    sup_say "error: $name died $((${#restart_times[@]})) times within 60 s (limit --max-restarts-per-min $max_restarts): giving up${log:+; see $log}"
    exit 1
  fi
  if [ "$ran_ms" -ge $((stable_run_s * 1000)) ]; then delay_ms="$backoff_ms"; fi
  sup_say "$name (pid $pid)${where} died: $how after $(ms_to_s "$ran_ms") s; restarting in $(ms_to_s "$delay_ms") s (restart ${#restart_times[@]} within 60 s, limit $max_restarts)"
  pause_s "$(ms_to_s "$delay_ms")"
  delay_ms=$((delay_ms * 2))
  if [ "$delay_ms" -gt "$backoff_max_ms" ]; then delay_ms="$backoff_max_ms"; fi
  if [ -n "$port" ] && lc_port_in_use "$port"; then
    sup_say "warning: port $port is in use by $(lc_port_user "$port"); $name will fail to listen until it is free"
  fi
done
