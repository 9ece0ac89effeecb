#!/usr/bin/env bash
# Starts traci_bridge against a running SUMO and waits for it to end; Ctrl-C stops it. Usage:
#   launch_scripts/start_bridge.sh [--sumo-port 8813] [--port 9100] [--log FILE] [--supervise] [traci_bridge args...]
# (e.g. --sublane, --bind 0.0.0.0, --log-level debug, --sumo-log FILE; see build/bin/traci_bridge --help)
#   --supervise  run it under launch_scripts/supervise.sh: restarted on the same port if it dies, or if it hangs
#                (its heartbeat file, beside --log or in $TMPDIR, stops; give start_sumo.sh --bridge-heartbeat
#                that file for SUMO's hangs)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

sumo_port=8813
port=9100
log=""
supervise=0
bridge_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --sumo-port) lc_require_value "$@"; sumo_port="$2"; shift ;;
    --port) lc_require_value "$@"; port="$2"; shift ;;
    --log) lc_require_value "$@"; log="$2"; shift ;;
    --supervise) supervise=1 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) bridge_args+=("$1") ;;
  esac
  shift
done

lc_valid_port "$sumo_port" || lc_die "--sumo-port must be a TCP port 1..65535, got '$sumo_port'"
lc_valid_port "$port" || lc_die "--port must be a TCP port 1..65535, got '$port'"
[ "$sumo_port" != "$port" ] || lc_die "--port and --sumo-port are both $port: give the bridge another port"
lc_ensure_built
bin="$(lc_build_dir)/bin/traci_bridge"
# traci_bridge checks its own options; a bad one is reported here before anything starts.
if ! check="$("$bin" --sumo-port "$sumo_port" --port "$port" "${bridge_args[@]}" --check-args 2>&1 >/dev/null)"; then
  lc_die "bad traci_bridge argument: $(echo "$check" | head -1) (see $bin --help)"
fi
lc_port_in_use "$sumo_port" || lc_die "nothing listens on SUMO port $sumo_port: start SUMO first (launch_scripts/start_sumo.sh --port $sumo_port)"
lc_require_free_port "$port" "the bridge"
cmd=("$bin" --sumo-port "$sumo_port" --port "$port" "${bridge_args[@]}")
if [ "$supervise" = 1 ]; then
  sup=("$lc_root/launch_scripts/supervise.sh" --name traci_bridge --port "$port")
  if [ -n "$log" ]; then sup+=(--log "$log" --supervisor-log "$(dirname "$log")/supervisor.log"); fi
  if [ -n "$log" ]; then heartbeat="$(dirname "$log")/bridge.heartbeat"; else heartbeat="${TMPDIR:-/tmp}/traci_bridge_$port.heartbeat"; fi
  sup+=(--heartbeat-file "$heartbeat")
  cmd+=(--heartbeat-file "$heartbeat")
  lc_log "the bridge's heartbeat: $heartbeat (start_sumo.sh --supervise --bridge-heartbeat $heartbeat restarts a hung SUMO)"
  lc_start "" "${sup[@]}" -- "${cmd[@]}"
else
  lc_start "$log" "${cmd[@]}"
fi
pid=$lc_last_pid
lc_wait_listening "$port" "$pid" 60 traci_bridge "$log"
lc_log "traci_bridge ($([ "$supervise" = 1 ] && echo "supervisor" || echo "pid") $pid) serving on port $port, SUMO on port $sumo_port; Ctrl-C stops it"
status=0
wait "$pid" || status=$?
lc_started_pids=()
lc_log "traci_bridge exited"
exit "$status"
