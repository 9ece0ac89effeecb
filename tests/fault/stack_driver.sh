#!/usr/bin/env bash
# Test driver: starts one SUMO + traci_bridge stack with lc_start_stack, exactly as train.sh and eval.sh
# do, writes the bridge's port to LOGDIR/bridge.port and waits until it is terminated (then the exit
# trap stops everything it started). Usage: stack_driver.sh BUILD_DIR LOGDIR
set -euo pipefail
export LC_BUILD_DIR="$1"
logs="$2"
source "$(dirname "${BASH_SOURCE[0]}")/../../launch_scripts/lib.sh"
source "$(dirname "${BASH_SOURCE[0]}")/../../launch_scripts/stack.sh"
bridge_args=()
sumo_args=(--no-step-log true)
lc_start_stack "$logs" 0 bridge_args sumo_args
echo "$lc_stack_bridge_port" >"$logs/bridge.port.tmp"
mv "$logs/bridge.port.tmp" "$logs/bridge.port"
lc_start "" sleep infinity
wait "$lc_last_pid"
