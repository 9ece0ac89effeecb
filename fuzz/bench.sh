#!/usr/bin/env bash
# Fuzz benchmark (bench/run.sh fuzz): builds the fuzz targets if needed, runs each libFuzzer target for
# --runs inputs (both at once: 2 jobs), then the socket fuzz against a real bridge over a real SUMO.
# Usage: bench/run.sh fuzz [--runs 1000000] [--socket-seconds 120] [--seed 1] [--no-socket]
# Prints one line per target:
#   bench fuzz: target=NAME inputs=N crashes=0 seconds=S exec_per_s=R corpus=C
#   bench fuzz: target=socket batches=B connections=C ... failures=0 seconds=S
# and exits non-zero (naming the artifact) if any target crashed or failed a check.
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/launch_scripts/lib.sh"

runs=1000000
socket_seconds=120
seed=1
socket=1
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift ;;
    --socket-seconds) socket_seconds="$2"; shift ;;
    --seed) seed="$2"; shift ;;
    --no-socket) socket=0 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) lc_die "unknown argument $1" ;;
  esac
  shift
done

build="$(lc_build_dir)"
[ -f "$build/CMakeCache.txt" ] || "$lc_root/launch_scripts/build.sh" >&2
fuzz_bin="$(sed -n 's/^LC_FUZZ_BINARY_DIR:PATH=//p' "$build/CMakeCache.txt")"
grep -q "^LC_CLANGXX:FILEPATH=/" "$build/CMakeCache.txt" && [ -n "$fuzz_bin" ] ||
  lc_die "no clang++ with libFuzzer in the build of $build (install clang libclang-rt-14-dev, then reconfigure)"
targets=(fuzz_targets)
[ "$socket" = 1 ] && targets+=(bridge_socket_fuzz traci_bridge)
cmake --build "$build" --target "${targets[@]}" >&2

out="$lc_root/runs/bench/fuzz"
mkdir -p "$out"
lc_log "libFuzzer targets, $runs inputs each, 2 jobs (logs and corpora in $out)"
pids=()
for target in bridge_request client_reply; do
  "$lc_root/fuzz/run_fuzz.sh" --bin-dir "$fuzz_bin" --target "$target" --runs "$runs" --work "$out/$target" \
    >"$out/$target.result" 2>&1 &
  pids+=("$!")
  lc_started_pids+=("$!")
done
status=0
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
lc_started_pids=()
cat "$out/bridge_request.result" "$out/client_reply.result"

if [ "$socket" = 1 ]; then
  lc_log "socket fuzz against traci_bridge over sumo, $socket_seconds s"
  "$build/bin/bridge_socket_fuzz" --seconds "$socket_seconds" --seed "$seed" >"$out/socket.log" 2>&1 || status=1
  grep -E "^(attack kinds|error replies|FAILURE|logs kept)" "$out/socket.log" >&2 || true
  grep "^bench fuzz:" "$out/socket.log" || { tail -5 "$out/socket.log" >&2; status=1; }
fi
exit "$status"
