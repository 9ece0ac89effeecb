#!/usr/bin/env bash
# The main job for now: builds if needed, starts SUMO and traci_bridge, runs a rollout, stops both.
# Usage:
#   launch_scripts/rollout.sh [--gui] [--gui-delay 100] [--sublane] [--sumo-port 8813] [--bridge-port 9100]
#                             [rollout args...] [-- sumo args...]
# --gui: sumo-gui, its view following the ego; --gui-delay: sumo-gui's --delay (default 100, see train.sh).
# SUMO args hold for every episode (SUMO's command line and the bridge's load on every reset).
# rollout defaults: --episodes 3 --controller random --density 15 --out runs/rollout/steps.csv
# (any rollout option given overrides its default; see build/bin/rollout --help).
# Logs: the --out file's directory gets sumo.log and bridge.log.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
source "$(dirname "${BASH_SOURCE[0]}")/stack.sh"

gui=0
sumo_port=8813
bridge_port=9100
bridge_args=()
rollout_args=()
sumo_args=()
out="$lc_root/runs/rollout/steps.csv"
while [ $# -gt 0 ]; do
  case "$1" in
    --gui) gui=1 ;;
    --gui-delay) lc_require_value "$@"; LC_GUI_DELAY_MS="$2"; shift ;;
    --sublane) bridge_args+=(--sublane) ;;
    --sumo-port) sumo_port="$2"; shift ;;
    --bridge-port) bridge_port="$2"; shift ;;
    --out) out="$2"; shift ;;
    --) shift; sumo_args=("$@"); break ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) rollout_args+=("$1") ;;
  esac
  shift
done
# Defaults for the rollout options the user did not give.
has_option() { local o; for o in "${rollout_args[@]}"; do [ "$o" = "$1" ] || [[ "$o" == "$1="* ]] && return 0; done; return 1; }
has_option --episodes || rollout_args+=(--episodes 3)
has_option --controller || rollout_args+=(--controller random)
has_option --density || rollout_args+=(--density 15)

lc_ensure_built
bin="$(lc_build_dir)/bin"
logs="$(dirname "$out")"
mkdir -p "$logs"
lc_require_free_port "$sumo_port" "SUMO's TraCI server"
lc_require_free_port "$bridge_port" "the bridge"

[ "$gui" = 0 ] || lc_require_display
lc_sumo_setup "$gui" sumo_args
sumo_binary="$lc_sumo_binary"
bridge_args=("${lc_bridge_load_args[@]}" "${bridge_args[@]}")
lc_start "$logs/sumo.log" "$sumo_binary" -c "$lc_root/sumo_net/lane_change.sumocfg" --remote-port "$sumo_port" \
  "${lc_sumo_gui_args[@]}" "${sumo_args[@]}"
sumo_pid=$lc_last_pid
lc_wait_listening "$sumo_port" "$sumo_pid" 30 "$sumo_binary" "$logs/sumo.log"
lc_log "$sumo_binary (pid $sumo_pid) listening on TraCI port $sumo_port (log $logs/sumo.log)"

lc_start "$logs/bridge.log" "$bin/traci_bridge" --sumo-port "$sumo_port" --port "$bridge_port" \
  --work-dir "$logs/bridge_work" "${bridge_args[@]}"
bridge_pid=$lc_last_pid
lc_wait_listening "$bridge_port" "$bridge_pid" 60 traci_bridge "$logs/bridge.log"
lc_log "traci_bridge (pid $bridge_pid) serving on port $bridge_port (log $logs/bridge.log)"

lc_log "rollout ${rollout_args[*]} --out $out"
status=0
# In the background so that a signal to this script is handled at once (the trap stops all three).
lc_start "" "$bin/rollout" --bridge "127.0.0.1:$bridge_port" --out "$out" "${rollout_args[@]}"
wait "$lc_last_pid" || status=$?
if [ "$status" -ne 0 ]; then
  lc_log "rollout failed (exit $status); last bridge log lines:"
  tail -n 5 "$logs/bridge.log" >&2 || true
  exit "$status"
fi
lc_log "done: per-step CSV $out; stopping traci_bridge (port $bridge_port) and $sumo_binary (port $sumo_port)"
