#!/usr/bin/env bash
# Watches a training run in sumo-gui: starts a sumo-gui + traci_bridge of its own and runs `agent watch`,
# which drives the ego with the run's newest policy (deterministic actions) and, between episodes, loads a
# newer one whenever the run has saved one (checkpoints/step_N.ckpt, checkpoints/latest.ckpt, policy.lcp,
# the newest by modification time). It only reads the run folder: it can watch a run while it trains.
# Each load is logged ("loaded policy from ...", then "loaded a newer policy from ..."). Runs until Ctrl-C.
# Usage:
#   launch_scripts/watch.sh runs/NAME [--delay 100] [--density 15] [--seed 1] [--time-limit-s T] [--sublane]
#                           [--logs DIR] [-- sumo args...]
#   --delay         sumo-gui's --delay (default 100: 10 ms per 0.1 s step, 10x real time; 1000: real time;
#                   --gui-delay is the same)
#   --density       traffic density, veh/km (default 15)
#   --seed          seed of the first episode, one more per episode (default 1)
#   --time-limit-s  episode time limit, s (default: the run's env.time_limit_s)
#   --logs          folder for the SUMO and bridge logs (default runs/watch/NAME)
#   sumo args       hold for every episode
# Needs a display; without one: Xvfb :5 -screen 0 1280x800x24 & DISPLAY=:5 launch_scripts/watch.sh runs/NAME
set -euo pipefail
here="$(dirname "${BASH_SOURCE[0]}")"
source "$here/lib.sh"
source "$here/stack.sh"

run_dir=""
logs=""
bridge_args=()
sumo_args=()
watch_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --delay|--gui-delay) lc_require_value "$@"; LC_GUI_DELAY_MS="$2"; shift ;;
    --density|--seed|--time-limit-s) lc_require_value "$@"; watch_args+=("$1" "$2"); shift ;;
    --logs) lc_require_value "$@"; logs="$2"; shift ;;
    --sublane) bridge_args+=(--sublane) ;;
    --) shift; sumo_args=("$@"); break ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    -*) lc_die "unknown option $1 (see --help)" ;;
    *) [ -z "$run_dir" ] || lc_die "one run folder only, got '$run_dir' and '$1'"; run_dir="$1" ;;
  esac
  shift
done
[ -n "$run_dir" ] || lc_die "give the run folder to watch, e.g. launch_scripts/watch.sh runs/pasac_pidlag_s1"
[ -d "$run_dir" ] || lc_die "run folder $run_dir does not exist (give runs/<name> of a training run)"
run_dir="$(cd "$run_dir" && pwd)"
logs="${logs:-$lc_root/runs/watch/$(basename "$run_dir")}"
case "$logs/" in "$run_dir"/*) lc_die "--logs $logs is inside the run folder: the watcher leaves it untouched, pick another" ;; esac

lc_ensure_built
agent_bin="$(lc_build_dir)/bin/agent"
[ -x "$agent_bin" ] || lc_die "agent is not built ($agent_bin missing): run launch_scripts/build.sh"
lc_start_stack "$logs/stack" 1 bridge_args sumo_args
cmd=("$agent_bin" watch --run "$run_dir" --bridge "127.0.0.1:$lc_stack_bridge_port" "${watch_args[@]}")
lc_log "${cmd[*]}"
lc_start "" "${cmd[@]}"
status=0
wait "$lc_last_pid" || status=$?
exit "$status"
