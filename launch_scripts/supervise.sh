#!/usr/bin/env bash
# Keeps one process (SUMO or traci_bridge) running: starts it, and when it dies restarts it with the same
# command (so on the same port), logging what died, when, how and that it was restarted. Stops it on exit,
# Ctrl-C or SIGTERM. Usage:
#   launch_scripts/supervise.sh --name NAME [--port PORT] [--log FILE] [--supervisor-log FILE] [--pid-file FILE]
#                               [--max-restarts-per-min 6] [--backoff-s 0.5] [--backoff-max-s 5]
#                               [--start-timeout-s 60] -- COMMAND [ARGS...]
#   --port       the TCP port COMMAND listens on: waited for after every start and named in the log
#   --log        COMMAND's output, appended (a header line per start); default: the console
#   --supervisor-log  where the supervisor's own lines go too (appended); they always go to stderr
#   --pid-file   rewritten with the running child's pid after every start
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
    --) shift; break ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) lc_die "unknown argument $1 (see --help; the command to supervise goes after --)" ;;
  esac
  shift
done
[ $# -gt 0 ] || lc_die "no command to supervise: give it after -- (see --help)"
[ -n "$name" ] || name="$(basename "$1")"
[ -z "$port" ] || lc_valid_port "$port" || lc_die "--port must be a TCP port 1..65535, got '$port'"
[[ "$max_restarts" =~ ^[1-9][0-9]*$ ]] || lc_die "--max-restarts-per-min must be a whole number >= 1, got '$max_restarts'"
for v in backoff_s backoff_max_s start_timeout_s; do
  [[ "${!v}" =~ ^[0-9]+(\.[0-9]+)?$ ]] || lc_die "--${v//_/-} must be a number of seconds, got '${!v}'"
done
command -v "$1" >/dev/null || lc_die "$1 not found (is it installed / built? see launch_scripts/install_deps.sh)"
cmd=("$@")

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
backoff_max_ms="$(s_to_ms "$backoff_max_s")"
delay_ms="$backoff_ms"
restart_times=()   # ms timestamps of the restarts within the last minute
starts=0
where="${port:+ on port $port}"

while :; do
  starts=$((starts + 1))
  if [ -n "$log" ]; then
    echo "---- $(date '+%Y-%m-%d %H:%M:%S') [supervise $name] start $starts: ${cmd[*]}" >>"$log"
    "${cmd[@]}" >>"$log" 2>&1 &
  else
    "${cmd[@]}" &
  fi
  pid=$!
  lc_started_pids=("$pid")
  if [ -n "$pid_file" ]; then echo "$pid" >"$pid_file"; fi
  started_ms="$(now_ms)"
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
  wait "$pid" 2>/dev/null || status=$?  # (2>: no "Killed" job notice from bash; the line below says it)
  lc_started_pids=()
  ran_ms=$(($(now_ms) - started_ms))
  how="$(describe_status "$status")"
  if [ "$starts" -eq 1 ] && [ "$listening" = 0 ] && [ "$ran_ms" -lt "$(s_to_ms "$start_timeout_s")" ]; then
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
