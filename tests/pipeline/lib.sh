# The prologue of the shell tests that run the pipeline (source it first: `source "$(dirname "$0")/lib.sh"`, with the
# test's arguments still in "$@"). The first argument is BUILD_DIR; the tests of the tiny_policy fixture get its run
# folder as the second (tests/pipeline/CMakeLists.txt).
# Sets:   build_dir  BUILD_DIR
#         root       the repository
#         tmp        a folder of this test's own under $TMPDIR (or /tmp), removed on exit; KEEP_TMP=1 keeps it
#         tiny       the --set flags of tiny.toml beside this file, for train.sh and eval.sh
# Exports LC_BUILD_DIR, LC_BLAS_CORE=keep (the machine's OpenBLAS kernels) and SUMO_HOME.
# Functions: fail MESSAGE (exit 1), at_exit COMMAND (run on exit, last added first, before tmp goes; quote it so
# that its variables are read then), stop PID (SIGTERM, then wait), config_value FILE SECTION KEY (a run's
# config.toml), tiny_policy (the fixture's run folder).
set -euo pipefail
build_dir="${1:?usage: $(basename "$0") BUILD_DIR}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export LC_BUILD_DIR="$build_dir" LC_BLAS_CORE=keep SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/lc_$(basename "$0" .sh)_XXXXXX")"
lc_test_exit_commands=()

at_exit() { lc_test_exit_commands+=("$1"); }

lc_test_cleanup() {
  local i
  for ((i = ${#lc_test_exit_commands[@]} - 1; i >= 0; i--)); do eval "${lc_test_exit_commands[$i]}" || true; done
  if [ -n "${KEEP_TMP:-}" ]; then echo "kept $tmp" >&2; else rm -rf "$tmp"; fi
}
trap lc_test_cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# stop PID: SIGTERM to a process the test started (the launch scripts stop their stacks on it), then waits for it.
stop() {
  [ -n "$1" ] || return 0
  kill -TERM "$1" 2>/dev/null || true
  wait "$1" 2>/dev/null || true
}

# config_value FILE SECTION KEY: prints KEY's value in [SECTION] of a config file the agent wrote (nothing without it).
config_value() {
  awk -v section="[$2]" -v key="$3" '/^\[/ { inside = ($0 == section); next }
    inside && index($0, key " = ") == 1 { print substr($0, length(key) + 4); exit }' "$1"
}

# tiny_sets FILE: prints SECTION.KEY=VALUE for each `key = value` line of FILE's [SECTION]s.
tiny_sets() {
  awk '/^[[:space:]]*(#|$)/ { next }
       /^\[/ { section = $0; gsub(/[][[:space:]]/, "", section); next }
       { line = $0; sub(/[[:space:]]*#.*/, "", line); eq = index(line, "=")
         key = substr(line, 1, eq - 1); value = substr(line, eq + 1)
         gsub(/^[[:space:]]+|[[:space:]]+$/, "", key); gsub(/^[[:space:]]+|[[:space:]]+$/, "", value)
         print section "." key "=" value }' "$1"
}
tiny=()
while IFS= read -r lc_set; do tiny+=(--set "$lc_set"); done < <(tiny_sets "$root/tests/pipeline/tiny.toml")
[ ${#tiny[@]} -gt 0 ] || fail "tests/pipeline/tiny.toml gave no keys"

# tiny_policy: prints the run folder of the tiny_policy fixture (the test's second argument, which tiny_policy.sh
# trained), or fails naming how to get one.
lc_tiny_policy_run="${2:-}"
tiny_policy() {
  [ -n "$lc_tiny_policy_run" ] && [ -s "$lc_tiny_policy_run/policy.lcp" ] || fail "no tiny policy in" \
    "'$lc_tiny_policy_run': run the test through ctest (fixture tiny_policy), or give it tiny_policy.sh's RUN_DIR"
  echo "$lc_tiny_policy_run"
}
