#!/usr/bin/env bash
# Draws the paper's figures from our runs (PNG, with /usr/bin/python3 + matplotlib).
# Usage:
#   launch_scripts/plots.sh --eval results            episode plots from results/traces/ -> results/plots/
#   launch_scripts/plots.sh --train LABEL=runs/NAME [--train LABEL=runs/NAME ...] [--out runs/plots]
#                                                     training curves -> <out>/training_curves.png (default runs/plots:
#                                                     results/plots holds the committed figures)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
py=/usr/bin/python3
export PYTHONPATH="$root${PYTHONPATH:+:$PYTHONPATH}"  # where python finds the plots package (plots/)
eval_dir=""
out=""
runs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --eval) eval_dir="$2"; shift ;;
    --train) runs+=(--run "$2"); shift ;;
    --out) out="$2"; shift ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "plots.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
if [ ${#runs[@]} -gt 0 ]; then
  out="${out:-$root/runs/plots}"
  "$py" -m plots.plot_training "${runs[@]}" --out "$out/training_curves.png"
fi
if [ -n "$eval_dir" ]; then
  out="${out:-$eval_dir/plots}"
  shopt -s nullglob
  for trace in "$eval_dir"/traces/*.csv; do
    name="$(basename "$trace" .csv)"
    "$py" -m plots.plot_episode --trace "$trace" --title "$name: first evaluation episode" \
      --out "$out/${name}_first.png"
    for pick in lane_change collision; do
      status=0
      "$py" -m plots.plot_episode --trace "$trace" --pick "$pick" \
        --title "$name: first evaluation episode with a ${pick/_/ }" --out "$out/${name}_${pick}.png" || status=$?
      [ "$status" -eq 0 ] || [ "$status" -eq 3 ] || exit "$status"
    done
  done
fi
