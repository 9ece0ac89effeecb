#!/usr/bin/env bash
# Looks at the environment: builds if needed, starts SUMO and traci_bridge (supervised, as train.sh does: a
# process that dies or hangs is restarted on its port), runs a rollout, stops everything.
# Usage:
#   launch_scripts/rollout.sh [--gui] [--gui-delay 100] [--sublane] [--sumo-port 8813] [--bridge-port 9100]
#                             [rollout args...] [-- sumo args...]
# --gui: sumo-gui, its view following the ego; --gui-delay: sumo-gui's --delay (default 100, see train.sh).
# SUMO args hold for every episode (SUMO's command line and the bridge's load on every reset).
# rollout defaults: --episodes 3 --controller random --density 15 --out runs/rollout/steps.csv
# (any rollout option given overrides its default; see build/bin/rollout --help).
# Logs: the --out file's directory gets sumo.log, bridge.log and supervisor.log (launch_scripts/stack.sh;
# LC_SUPERVISE=0 starts the two without supervisors).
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
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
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
lc_start_stack "$logs" "$gui" bridge_args sumo_args "$sumo_port" "$bridge_port"
bridge_port="$lc_stack_bridge_port"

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
lc_log "done: per-step CSV $out; stopping traci_bridge (port $bridge_port) and SUMO (port $sumo_port)"
