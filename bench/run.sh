#!/usr/bin/env bash
# Benchmarks. Usage: bench/run.sh env | agent | fuzz | soak | checkpoint   (each prints its result as its last line(s))
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
case "${1:-}" in
  env)   shift; exec "$here/env/run.sh" "$@" ;;
  agent) shift; exec "$here/agent/run.sh" "$@" ;;
  fuzz)  shift; exec "$here/../fuzz/bench.sh" "$@" ;;
  soak)  shift; exec "$here/soak/run.sh" "$@" ;;
  checkpoint) shift; "$here/../launch_scripts/build.sh" >/dev/null; exec "$here/../build/bin/checkpoint_bench" "$@" ;;
  *) echo "usage: bench/run.sh env|agent|fuzz|soak|checkpoint [args...]" >&2; exit 2 ;;
esac
