#!/usr/bin/env bash
# Trains PASAC-PIDLag (default) or PASAC with the paper's settings: starts SUMO + traci_bridge (one pair per
# --bridges), runs `agent train`, stops everything on exit or Ctrl-C (the agent saves a checkpoint first).
# Usage:
#   launch_scripts/train.sh [--algorithm pasac_pidlag|pasac|pasac_lag|pasac_penalty] [--config FILE] [--quick] [--shield] [--bridges 1]
#                           [--gui] [--gui-delay 100] [--sublane] [agent train args...] [-- sumo args...]
#   --config     the agent config file (default configs/<algorithm>.toml; its agent.algorithm decides)
#   --gui        sumo-gui: its view follows the ego (orange while the TTC cost is 1, a cyan ring on a lane change)
#   --gui-delay  sumo-gui's --delay (default 100: 10 ms per 0.1 s step, 10x real time; 1000: real time; 0: flat out)
#   sumo args    hold for every episode (SUMO's command line and the bridge's load on every reset)
#   --quick      a short run: 20,000 steps, learning from step 2,000 (the full run is 400,000 steps)
#   --shield     train with the lane-change shield (--set agent.lane_change_shield=true; not the paper)
#   --runs-dir   where run folders go (default runs/)
#   agent train args, e.g. --seed 2 --run-name my_run --set pid.pid_form=incremental --resume runs/NAME
# The run folder is runs/<algorithm>_s<seed> unless --run-name is given; SUMO and bridge logs go to
# <run folder>/stack<i>/.
set -euo pipefail
here="$(dirname "${BASH_SOURCE[0]}")"
source "$here/lib.sh"
source "$here/stack.sh"

algorithm=pasac_pidlag
bridges=1
gui=0
quick=0
bridge_args=()
sumo_args=()
agent_args=()
run_name=""
config=""
runs_dir="$lc_root/runs"
resume=""
seed=1
while [ $# -gt 0 ]; do
  case "$1" in
    --algorithm) algorithm="$2"; shift ;;
    --config) lc_require_value "$@"; config="$2"; shift ;;
    --bridges) bridges="$2"; shift ;;
    --gui) gui=1 ;;
    --gui-delay) lc_require_value "$@"; LC_GUI_DELAY_MS="$2"; shift ;;
    --quick) quick=1 ;;
    --shield) agent_args+=(--set agent.lane_change_shield=true) ;;
    --sublane) bridge_args+=(--sublane) ;;
    --run-name) run_name="$2"; shift ;;
    --runs-dir) runs_dir="$2"; shift ;;
    --resume) resume="$2"; shift ;;
    --seed) seed="$2"; shift ;;
    --) shift; sumo_args=("$@"); break ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) agent_args+=("$1") ;;
  esac
  shift
done
case "$algorithm" in pasac|pasac_pidlag|pasac_lag|pasac_penalty) ;; *) lc_die "--algorithm must be pasac, pasac_pidlag, pasac_lag or pasac_penalty, got '$algorithm'" ;; esac
[[ "$bridges" =~ ^[1-8]$ ]] || lc_die "--bridges must be 1..8, got '$bridges'"
config="${config:-$lc_root/configs/$algorithm.toml}"
[ -f "$config" ] || lc_die "--config $config: no such file"

lc_ensure_built
agent_pid=""
if [ -z "$run_name" ]; then
  run_name="${algorithm}_s${seed}"
  if [ "$quick" = 1 ]; then run_name="${run_name}_quick"; fi
fi
run_dir="${resume:-$runs_dir/$run_name}"
if [ -z "$resume" ] && [ -e "$run_dir/checkpoints/latest.ckpt" ]; then
  lc_die "$run_dir already holds a run: continue it with --resume $run_dir, or pick --run-name"
fi
mkdir -p "$run_dir"
lc_start_stacks "$bridges" "$run_dir/stack" "$gui" bridge_args sumo_args

cmd=("$(lc_build_dir)/bin/agent" train "${lc_stack_bridge_flags[@]}")
if [ -n "$resume" ]; then
  cmd+=(--resume "$resume")
else
  cmd+=(--config "$config" --seed "$seed" --runs-dir "$(dirname "$run_dir")" --run-name "$(basename "$run_dir")")
fi
if [ "$quick" = 1 ]; then cmd+=(--total-steps 20000 --set agent.learning_starts=2000); fi
cmd+=("${agent_args[@]}")
lc_log "${cmd[*]}"
status=0
# In the background so a Ctrl-C reaches the agent (it saves a checkpoint) before the trap stops the stacks.
agent_pid=""
trap 'lc_log "interrupted"; if [ -n "$agent_pid" ]; then kill -INT "$agent_pid" 2>/dev/null || true; wait "$agent_pid" || true; fi; exit 130' INT TERM
"${cmd[@]}" &
agent_pid=$!
wait "$agent_pid" || status=$?
if [ "$status" -eq 0 ]; then lc_log "done: run folder $run_dir (policy $run_dir/policy.lcp)"; fi
exit "$status"
