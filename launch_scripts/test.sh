#!/usr/bin/env bash
# Sets everything up (Debian packages, build) and runs the whole test suite with ctest.
# Usage: launch_scripts/test.sh [ctest args...]   e.g. -L sumo (SUMO tests only), -LE sumo (no SUMO)
# The tests' temporary files go to a folder of this run ($TMPDIR for ctest): a passing test removes what it writes,
# so anything left there fails the run, and the folder is kept (with a failed test's logs) for a look.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/install_deps.sh"
"$root/launch_scripts/build.sh"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
# Tests keep the machine's OpenBLAS kernels (OPENBLAS_CORETYPE as set); only a user's agent switches them.
export LC_BLAS_CORE=keep
cd "$root/build"
tests_tmp="$(mktemp -d "${TMPDIR:-/tmp}/lc_tests_XXXXXX")"
status=0
TMPDIR="$tests_tmp" ctest --output-on-failure --timeout 600 "$@" || status=$?
left="$(find "$tests_tmp" -mindepth 1 -maxdepth 1 -printf '  %f\n' | sort)"
if [ -n "$left" ]; then
  echo "test.sh: the tests left these in their temporary folder (kept) $tests_tmp:" >&2
  echo "$left" >&2
  [ "$status" -ne 0 ] || status=1
else
  rmdir "$tests_tmp"
fi
exit "$status"
