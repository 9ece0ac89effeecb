#!/usr/bin/env bash
# Sets everything up (Debian packages, build) and runs the whole test suite with ctest.
# Usage: launch_scripts/test.sh [ctest args...]   e.g. -L sumo (SUMO tests only), -LE sumo (no SUMO)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/install_deps.sh"
"$root/launch_scripts/build.sh"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
# Tests keep the machine's OpenBLAS kernels (OPENBLAS_CORETYPE as set); only a user's agent switches them.
export LC_BLAS_CORE=keep
cd "$root/build"
ctest --output-on-failure --timeout 600 "$@"
