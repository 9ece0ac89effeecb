#!/usr/bin/env bash
# Configures and builds the project into build/ (Release). Usage: launch_scripts/build.sh [--programs] [cmake args...]
# --programs builds only the programs (agent, traci_bridge, rollout), not the tests and benchmarks.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
targets=()
if [ "${1:-}" = "--programs" ]; then
  shift
  targets=(--target agent traci_bridge rollout)
fi
generator=()
command -v ninja >/dev/null 2>&1 && [ ! -f "$root/build/Makefile" ] && generator=(-G Ninja)
cmake -S "$root" -B "$root/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$root/build" -j "$(nproc)" "${targets[@]}"
