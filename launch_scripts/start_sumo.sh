#!/usr/bin/env bash
# Starts SUMO (or sumo-gui) with a TraCI port on the lane-change scenario and waits for it to end;
# Ctrl-C stops it. Usage:
#   launch_scripts/start_sumo.sh [--gui] [--gui-delay 100] [--port 8813] [--sumocfg FILE] [--log FILE] [--supervise]
#                                [--bridge-heartbeat FILE] [-- sumo args...]
#   --gui-delay  sumo-gui's --delay (default 100: 10 ms per 0.1 s step, 10x real time; 1000: real time)
#   The bridge reloads SUMO on every reset: give it the same SUMO options (launch_scripts/start_bridge.sh
#   --sumo-arg=OPT ...), with --gui also --gui-view --sumo-arg=--delay --sumo-arg=MS, or they hold for the
#   first episode only (train.sh, eval.sh, rollout.sh and watch.sh do this themselves).
#   --supervise  run it under launch_scripts/supervise.sh: restarted on the same port whenever it ends
#                (it ends whenever its TraCI client closes), supervisor lines on the console
#   --bridge-heartbeat FILE  with --supervise: the heartbeat file of its bridge (start_bridge.sh --supervise
#                names it): a SUMO the bridge reports hung (a TraCI call unanswered past its limit) is restarted
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
source "$(dirname "${BASH_SOURCE[0]}")/stack.sh"

port=8813
gui=0
supervise=0
bridge_heartbeat=""
sumocfg="$lc_root/sumo_net/lane_change.sumocfg"
log=""
sumo_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --gui) gui=1 ;;
    --gui-delay) lc_require_value "$@"; LC_GUI_DELAY_MS="$2"; shift ;;
    --supervise) supervise=1 ;;
    --bridge-heartbeat) lc_require_value "$@"; bridge_heartbeat="$2"; shift ;;
    --port) lc_require_value "$@"; port="$2"; shift ;;
    --sumocfg) lc_require_value "$@"; sumocfg="$2"; shift ;;
    --log) lc_require_value "$@"; log="$2"; shift ;;
    --) shift; sumo_args=("$@"); break ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) lc_die "unknown argument $1 (see --help; SUMO's own options go after --)" ;;
  esac
  shift
done

lc_valid_port "$port" || lc_die "--port must be a TCP port 1..65535, got '$port'"
lc_sumo_setup "$gui" sumo_args
binary="$lc_sumo_binary"
extra=("${lc_sumo_gui_args[@]}")
lc_require_sumo "$binary"
lc_require_file "$sumocfg" "scenario config"
[ "$gui" = 0 ] || lc_require_display
lc_require_free_port "$port" "SUMO's TraCI server"
[ -z "$bridge_heartbeat" ] || [ "$supervise" = 1 ] || lc_die "--bridge-heartbeat needs --supervise (the supervisor reads it)"
cmd=("$binary" -c "$sumocfg" --remote-port "$port" "${extra[@]}" "${sumo_args[@]}")
if [ "$supervise" = 1 ]; then
  sup=("$lc_root/launch_scripts/supervise.sh" --name "$binary" --port "$port")
  if [ -n "$log" ]; then sup+=(--log "$log" --supervisor-log "$(dirname "$log")/supervisor.log"); fi
  if [ -n "$bridge_heartbeat" ]; then sup+=(--client-heartbeat-file "$bridge_heartbeat"); fi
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
