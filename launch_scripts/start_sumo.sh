#!/usr/bin/env bash
# Starts SUMO (or sumo-gui) with a TraCI port on the lane-change scenario and waits for it to end;
# Ctrl-C stops it. Usage:
#   launch_scripts/start_sumo.sh [--gui] [--port 8813] [--sumocfg FILE] [--log FILE] [--supervise] [-- sumo args...]
#   --supervise  run it under launch_scripts/supervise.sh: restarted on the same port whenever it ends
#                (it ends whenever its TraCI client closes), supervisor lines on the console
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

port=8813
gui=0
supervise=0
sumocfg="$lc_root/sumo_net/lane_change.sumocfg"
log=""
sumo_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --gui) gui=1 ;;
    --supervise) supervise=1 ;;
    --port) lc_require_value "$@"; port="$2"; shift ;;
    --sumocfg) lc_require_value "$@"; sumocfg="$2"; shift ;;
    --log) lc_require_value "$@"; log="$2"; shift ;;
    --) shift; sumo_args=("$@"); break ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) lc_die "unknown argument $1 (see --help; SUMO's own options go after --)" ;;
  esac
  shift
done

lc_valid_port "$port" || lc_die "--port must be a TCP port 1..65535, got '$port'"
binary=sumo
extra=()
if [ "$gui" = 1 ]; then
  binary=sumo-gui
  extra=(--start true --quit-on-end true)
fi
lc_require_sumo "$binary"
lc_require_file "$sumocfg" "scenario config"
[ "$gui" = 0 ] || lc_require_display
lc_require_free_port "$port" "SUMO's TraCI server"
cmd=("$binary" -c "$sumocfg" --remote-port "$port" "${extra[@]}" "${sumo_args[@]}")
if [ "$supervise" = 1 ]; then
  sup=("$lc_root/launch_scripts/supervise.sh" --name "$binary" --port "$port")
  if [ -n "$log" ]; then sup+=(--log "$log" --supervisor-log "$(dirname "$log")/supervisor.log"); fi
  lc_start "" "${sup[@]}" -- "${cmd[@]}"
else
  lc_start "$log" "${cmd[@]}"
fi
pid=$lc_last_pid
lc_wait_listening "$port" "$pid" 30 "$binary" "$log"
lc_log "$binary ($([ "$supervise" = 1 ] && echo "supervisor" || echo "pid") $pid) listening on TraCI port $port; Ctrl-C stops it"
status=0
wait "$pid" || status=$?
lc_started_pids=()
lc_log "$binary exited"
exit "$status"
