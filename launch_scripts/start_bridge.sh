#!/usr/bin/env bash
# Starts traci_bridge against a running SUMO and waits for it to end; Ctrl-C stops it. Usage:
#   launch_scripts/start_bridge.sh [--sumo-port 8813] [--port 9100] [--log FILE] [traci_bridge args...]
# (e.g. --sublane, --bind 0.0.0.0, --log-level debug; see build/bin/traci_bridge --help)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

sumo_port=8813
port=9100
log=""
bridge_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --sumo-port) sumo_port="$2"; shift ;;
    --port) port="$2"; shift ;;
    --log) log="$2"; shift ;;
    -h|--help) sed -n '2,4p' "$0"; exit 0 ;;
    *) bridge_args+=("$1") ;;
  esac
  shift
done

lc_ensure_built
lc_port_in_use "$sumo_port" || lc_die "nothing listens on SUMO port $sumo_port: start SUMO first (launch_scripts/start_sumo.sh --port $sumo_port)"
lc_require_free_port "$port" "the bridge"
lc_start "$log" "$(lc_build_dir)/bin/traci_bridge" --sumo-port "$sumo_port" --port "$port" "${bridge_args[@]}"
pid=$lc_last_pid
lc_wait_listening "$port" "$pid" 60 traci_bridge "$log"
lc_log "traci_bridge (pid $pid) serving on port $port, SUMO on port $sumo_port; Ctrl-C stops it"
wait "$pid" || true
lc_started_pids=()
lc_log "traci_bridge exited"
