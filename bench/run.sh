#!/usr/bin/env bash
# Benchmarks. Usage: bench/run.sh env | agent   (each prints its result as its last line)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
case "${1:-}" in
  env)   shift; exec "$here/env/run.sh" "$@" ;;
  agent) shift; exec "$here/agent/run.sh" "$@" ;;
  *) echo "usage: bench/run.sh env|agent [args...]" >&2; exit 2 ;;
esac
