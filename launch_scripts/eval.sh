#!/usr/bin/env bash
# Evaluates policies and SUMO's own driver (docs/design_choices.md, Evaluation): starts SUMO + traci_bridge pairs (--bridges,
# default 2: episodes are shared out), runs `agent eval`, writes eval.csv, eval.md, eval_episodes.csv,
# traces/ and the episode plots into --out, and stops everything on exit or Ctrl-C.
# Usage:
#   launch_scripts/eval.sh [--policy LABEL=PATH ...] [--no-sumo-driver | --sumo-driver-only] [--out results] [--bridges 2]
#                          [--gui] [--gui-delay 100] [--sublane]
#                          [agent eval args, e.g. --episodes 20 --densities 10,15,18] [-- sumo args...]
#   --gui        one bridge over sumo-gui, its view following the ego; --gui-delay: sumo-gui's --delay (default 100, see train.sh)
#   sumo args    hold for every episode (SUMO's command line and the bridge's load on every reset)
#   --set eval.longitudinal_shield=policy|on|off   each policy's own longitudinal shield (default), also the config's
#                for policies without one, or none at all (the learned actor alone); any agent eval --set works so
# Without --policy it evaluates the committed policies in results/policies/ (pasac_pidlag_shield_rcoll_blind,
# pasac_pidlag_shield, pasac_shield, pasac_pidlag, pasac: those present); --sumo-driver-only evaluates SUMO's driver alone.
set -euo pipefail
here="$(dirname "${BASH_SOURCE[0]}")"
source "$here/lib.sh"
source "$here/stack.sh"

bridges=2
gui=0
sumo_driver=1
out="$lc_root/results"
policies=()
committed=1
bridge_args=()
sumo_args=()
eval_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --policy) policies+=("$2"); shift ;;
    --no-sumo-driver) sumo_driver=0 ;;
    --sumo-driver-only) sumo_driver=1; committed=0 ;;
    --out) out="$2"; shift ;;
    --bridges) bridges="$2"; shift ;;
    --gui) gui=1; bridges=1 ;;
    --gui-delay) lc_require_value "$@"; LC_GUI_DELAY_MS="$2"; shift ;;
    --sublane) bridge_args+=(--sublane) ;;
    --) shift; sumo_args=("$@"); break ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) eval_args+=("$1") ;;
  esac
  shift
done
[[ "$bridges" =~ ^[1-8]$ ]] || lc_die "--bridges must be 1..8, got '$bridges'"
if [ ${#policies[@]} -eq 0 ] && [ "$committed" = 1 ]; then
  for name in pasac_pidlag_shield_rcoll_blind pasac_pidlag_shield pasac_shield pasac_pidlag pasac; do
    f="$lc_root/results/policies/$name.lcp"
    if [ -f "$f" ]; then policies+=("$name=$f"); fi
  done
  [ ${#policies[@]} -gt 0 ] || [ "$sumo_driver" = 1 ] || lc_die "no --policy given and no committed policies in results/policies/"
fi

lc_ensure_built
mkdir -p "$out"
lc_start_stacks "$bridges" "$out/logs/stack" "$gui" bridge_args sumo_args
cmd=("$(lc_build_dir)/bin/agent" eval "${lc_stack_bridge_flags[@]}" --out "$out")
for p in "${policies[@]}"; do cmd+=(--policy "$p"); done
if [ "$sumo_driver" = 1 ]; then cmd+=(--sumo-driver); fi
cmd+=("${eval_args[@]}")
lc_log "${cmd[*]}"
"${cmd[@]}" &
wait "$!"
lc_log "done: $out/eval.csv, $out/eval.md"
"$here/plots.sh" --eval "$out" || lc_log "plots skipped (see above)"
