#!/usr/bin/env bash
# Runs one libFuzzer target from fresh seeds and prints one result line:
#   bench fuzz: target=NAME inputs=N crashes=0|1 seconds=S exec_per_s=R corpus=C
# Usage: fuzz/run_fuzz.sh --bin-dir DIR --target bridge_request|client_reply (--runs N | --seconds S) [--work DIR]
# A crash (or any failed check, leak, timeout) prints crashes=1 and artifact=PATH, and exits 1.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin_dir="" target="" runs="" seconds="" work=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bin-dir) bin_dir="$2"; shift ;;
    --target) target="$2"; shift ;;
    --runs) runs="$2"; shift ;;
    --seconds) seconds="$2"; shift ;;
    --work) work="$2"; shift ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "run_fuzz.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
[ -n "$bin_dir" ] && [ -n "$target" ] || { echo "run_fuzz.sh: --bin-dir and --target are required" >&2; exit 2; }
[ -n "$runs$seconds" ] || { echo "run_fuzz.sh: give --runs N or --seconds S" >&2; exit 2; }
fuzzer="$bin_dir/${target}_fuzzer"
[ -x "$fuzzer" ] || { echo "run_fuzz.sh: $fuzzer not built" >&2; exit 2; }
work="${work:-$bin_dir/fuzz-work}"
seeds="$work/seeds"
corpus="$work/corpus/$target"
artifacts="$work/artifacts"
log="$work/$target.log"
rm -rf "$seeds/$target" "$corpus"
mkdir -p "$seeds" "$corpus" "$artifacts"
rm -f "$artifacts/$target-"*
"$bin_dir/make_seeds" "$seeds"

# No allocation stacks in ASan's bookkeeping (a third of the time of a JSON-heavy input); re-run an
# artifact with ASAN_OPTIONS unset for a report that names where freed or leaked memory was allocated.
export ASAN_OPTIONS="${ASAN_OPTIONS:-malloc_context_size=0}"
limit=()
[ -n "$runs" ] && limit+=("-runs=$runs")
[ -n "$seconds" ] && limit+=("-max_total_time=$seconds")
start=$(date +%s.%N)
set +e
"$fuzzer" "${limit[@]}" -dict="$here/protocol.dict" -timeout=10 -print_final_stats=1 \
  -artifact_prefix="$artifacts/$target-" "$corpus" "$seeds/$target" >"$log" 2>&1
rc=$?
set -e
end=$(date +%s.%N)
inputs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
inputs="${inputs:-0}"
secs="$(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.1f", b-a}')"
rate="$(awk -v n="$inputs" -v s="$secs" 'BEGIN{printf "%.0f", (s > 0) ? n / s : 0}')"
count="$(find "$corpus" -type f | wc -l)"
artifact="$(ls "$artifacts/$target-"* 2>/dev/null | head -1 || true)"
crashes=0
if [ "$rc" -ne 0 ] || [ -n "$artifact" ]; then crashes=1; fi
echo "bench fuzz: target=$target inputs=$inputs crashes=$crashes seconds=$secs exec_per_s=$rate corpus=$count${artifact:+ artifact=$artifact}"
if [ "$crashes" -ne 0 ]; then
  echo "fuzz target $target failed (exit $rc); artifact: ${artifact:-none}; log: $log" >&2
  grep -E "fuzz check failed|ERROR: |runtime error" "$log" | head -5 >&2 || true
  exit 1
fi
