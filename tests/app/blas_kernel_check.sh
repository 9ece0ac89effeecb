#!/usr/bin/env bash
# The agent's own choice of OpenBLAS kernels is checked before use: kernels it switches to are compared with
# plain loops, and on a mismatch (injected here) it goes back to the machine's kernels and says so.
# Usage: blas_kernel_check.sh AGENT_BINARY
set -euo pipefail
agent="$1"
fail() { echo "FAIL: $*" >&2; exit 1; }
machine="$(LC_BLAS_CORE=keep "$agent" kernels)"
echo "keep:     $machine"
machine_core="$(sed -E 's/^OpenBLAS kernels ([^ ]+) .*/\1/' <<<"$machine")"
grep -q "checked" <<<"$machine" && fail "LC_BLAS_CORE=keep ran a check it should not need"
# Prescott (SSE3) kernels run on every x86-64 CPU; pick Nehalem instead if they are the machine's own.
other=Prescott
[ "$machine_core" != Prescott ] || other=Nehalem
switched="$(LC_BLAS_CORE=$other "$agent" kernels)"
echo "switched: $switched"
grep -q "^OpenBLAS kernels $other .*set by the agent" <<<"$switched" || fail "LC_BLAS_CORE=$other did not switch kernels"
grep -q "$other kernels checked against plain loops: max relative error" <<<"$switched" || fail "the switch was not checked"
failed="$(LC_BLAS_CORE=$other LC_BLAS_CHECK_INJECT_ERROR=1 "$agent" kernels 2>"${TMPDIR:-/tmp}/blas_check_stderr.$$")"
warning="$(cat "${TMPDIR:-/tmp}/blas_check_stderr.$$")"; rm -f "${TMPDIR:-/tmp}/blas_check_stderr.$$"
echo "failed:   $failed"
grep -q "^OpenBLAS kernels $machine_core " <<<"$failed" || fail "after a failed check the agent did not go back to $machine_core"
grep -q "FAILED the check against plain loops" <<<"$failed" || fail "the description does not say the check failed"
grep -q "warning: OpenBLAS $other kernels FAILED" <<<"$warning" || fail "no warning on stderr"
echo "PASS: blas_kernel_check"
