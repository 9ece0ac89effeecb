#!/usr/bin/env bash
# Soak benchmark: one long training run on 2 supervised SUMO + traci_bridge stacks (launch_scripts/train.sh,
# the paper's PASAC-PIDLag settings), sampling every process's resident memory, the bridges' open file
# descriptors and the training rate, to show that nothing grows and nothing slows down.
# Usage: bench/soak/run.sh [--steps 200000] [--every-s 20] [--out runs/bench_soak] [--set section.key=value ...]
#   --set   passed on to agent train (e.g. smaller networks for a quicker soak of the same processes)
# Writes OUT/samples.csv (one row per sample and process) and prints, as its last line,
#   bench soak: steps=N minutes=M sps_first=A sps_last=B sps_ratio=B/A rss_ratio_bridges=... fds=S->E ...
# Ratios compare the last tenth of the run with its first tenth (after learning starts).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
steps=200000
every_s=20
out="$root/runs/bench_soak"
sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift ;;
    --every-s) every_s="$2"; shift ;;
    --out) out="$2"; shift ;;
    --set) sets+=(--set "$2"); shift ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "bench/soak/run.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$steps" =~ ^[0-9]+$ ]] && [ "$steps" -ge 20000 ] || { echo "bench/soak/run.sh: --steps must be >= 20000" >&2; exit 2; }
[ ! -e "$out" ] || { echo "bench/soak/run.sh: $out exists: remove it or give --out" >&2; exit 2; }
mkdir -p "$out"
run="$out/run"
samples="$out/samples.csv"
echo "wall_s,global_step,process,pid,rss_kb,fds,buffer_transitions" >"$samples"

"$root/launch_scripts/train.sh" --bridges 2 --runs-dir "$out" --run-name run --total-steps "$steps" \
  --set train.log_every_steps=1000 "${sets[@]}" >"$out/train.out" 2>&1 &
train_pid=$!
trap 'kill -INT "$train_pid" 2>/dev/null || true; wait "$train_pid" 2>/dev/null || true' INT TERM

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
fds() { ls "/proc/$1/fd" 2>/dev/null | wc -l; }
last_step() { tail -n +2 "$run/progress.csv" 2>/dev/null | tail -1 | cut -d, -f1 | grep -E '^[0-9]+$' || echo 0; }

start=$SECONDS
sample() {
  local step agent
  step="$(last_step)"
  agent="$(pgrep -f -- "bin/agent train.*--run-name run" | head -1 || true)"
  # The replay buffer is reserved up front and its pages become resident as it fills (96 B per transition).
  [ -n "$agent" ] && echo "$((SECONDS - start)),$step,agent,$agent,$(rss_kb "$agent"),$(fds "$agent"),$step" >>"$samples"
  for i in 1 2; do
    for p in sumo bridge; do
      local f="$run/stack$i/$p.pid"
      [ -f "$f" ] || continue
      local pid
      pid="$(cat "$f")"
      echo "$((SECONDS - start)),$step,${p}$i,$pid,$(rss_kb "$pid"),$(fds "$pid")," >>"$samples"
    done
  done
}
while kill -0 "$train_pid" 2>/dev/null; do
  sample
  for _ in $(seq "$every_s"); do kill -0 "$train_pid" 2>/dev/null && sleep 1; done
done
status=0
wait "$train_pid" || status=$?
[ "$status" -eq 0 ] || { tail -20 "$out/train.out" >&2; echo "bench soak: training failed (exit $status)" >&2; exit 1; }
/usr/bin/python3 "$root/bench/soak/summarise.py" "$out"
