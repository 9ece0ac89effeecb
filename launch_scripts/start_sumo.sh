#!/usr/bin/env bash
# Starts SUMO (or sumo-gui) with a TraCI port on the lane-change scenario and waits for it to end;
# Ctrl-C stops it. Usage:
#   launch_scripts/start_sumo.sh [--gui] [--port 8813] [--sumocfg FILE] [--log FILE] [-- sumo args...]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

port=8813
gui=0
sumocfg="$lc_root/sumo_net/lane_change.sumocfg"
log=""
sumo_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --gui) gui=1 ;;
    --port) port="$2"; shift ;;
    --sumocfg) sumocfg="$2"; shift ;;
    --log) log="$2"; shift ;;
    --) shift; sumo_args=("$@"); break ;;
    -h|--help) sed -n '2,4p' "$0"; exit 0 ;;
    *) lc_die "unknown argument $1 (see --help)" ;;
  esac
  shift
done

[ -f "$sumocfg" ] || lc_die "scenario config $sumocfg not found"
lc_require_free_port "$port" "SUMO's TraCI server"
binary=sumo
extra=()
if [ "$gui" = 1 ]; then
  lc_require_display
  binary=sumo-gui
  extra=(--start true --quit-on-end true)
fi
command -v "$binary" >/dev/null || lc_die "$binary not found: run launch_scripts/install_deps.sh"
lc_start "$log" "$binary" -c "$sumocfg" --remote-port "$port" "${extra[@]}" "${sumo_args[@]}"
pid=$lc_last_pid
lc_wait_listening "$port" "$pid" 30 "$binary" "$log"
lc_log "$binary (pid $pid) listening on TraCI port $port; Ctrl-C stops it"
wait "$pid" || true
lc_started_pids=()
lc_log "$binary exited"
