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
# A resumed run keeps the kernels it trained with (blas_kernels.txt in its folder) unless LC_BLAS_CORE is set;
# a set this CPU cannot run is refused with a message, and a folder without the file leaves the choice as it was.
run_dir="$(mktemp -d)"
trap 'rm -rf "$run_dir"' EXIT
echo "$other" > "$run_dir/blas_kernels.txt"
resumed="$(env -u LC_BLAS_CORE "$agent" kernels --run "$run_dir")"
echo "resumed:  $resumed"
grep -q "^OpenBLAS kernels $other .*set by the agent; the run's kernels ($run_dir/blas_kernels.txt)" <<<"$resumed" ||
  fail "a resume of a run trained on $other does not run $other"
grep -q "$other kernels checked against plain loops" <<<"$resumed" || fail "the run's kernels were not checked"
kept="$(LC_BLAS_CORE=keep "$agent" kernels --run "$run_dir")"
grep -q "^OpenBLAS kernels $machine_core " <<<"$kept" || fail "LC_BLAS_CORE=keep did not win over the run's kernels"
grep -q "the run's kernels" <<<"$(LC_BLAS_CORE=auto "$agent" kernels --run "$run_dir")" &&
  fail "LC_BLAS_CORE=auto did not choose anew"
echo "NoSuchKernels" > "$run_dir/blas_kernels.txt"
unknown="$(env -u LC_BLAS_CORE "$agent" kernels --run "$run_dir")"
grep -q "names 'NoSuchKernels', which this CPU does not run: kernels chosen anew" <<<"$unknown" ||
  fail "a run file naming unknown kernels is not reported: $unknown"
rm "$run_dir/blas_kernels.txt"
grep -q "the run's kernels" <<<"$(LC_BLAS_CORE=keep "$agent" kernels --run "$run_dir")" && fail "no file, yet 'the run's kernels'"
# Without AVX-512 on an AVX2 machine, "auto" times other kernel sets and runs the fastest one that is at least
# 1.2x the machine's (a slower or equal one would not be worth the switch).
if grep -qw avx2 /proc/cpuinfo && ! grep -qw avx512f /proc/cpuinfo && [[ "$machine_core" =~ ^(Haswell|Zen)$ ]]; then
  auto="$(LC_BLAS_CORE=auto "$agent" kernels)"
  echo "auto:     $auto"
  rates="$(sed -nE 's/.*GEMM rates probed: ([^;]*) GFLOP\/s.*/\1/p' <<<"$auto")"
  [ -n "$rates" ] || fail "auto on an AVX2 machine without AVX-512 did not probe other kernels"
  want="$(tr ',' '\n' <<<"$rates" | awk -v m="$machine_core" 'NF == 2 {
      if ($1 == m) base = $2; else if ($2 > best_rate) { best = $1; best_rate = $2 } }
    END { print (best != "" && best_rate >= 1.2 * base) ? best : m }')"
  chosen="$(sed -E 's/^OpenBLAS kernels ([^ ]+) .*/\1/' <<<"$auto")"
  [ "$chosen" = "$want" ] || fail "auto runs $chosen, but the probed rates ($rates) make $want the choice"
  [ "$chosen" = "$machine_core" ] || grep -q "$chosen kernels checked against plain loops" <<<"$auto" ||
    fail "the probed kernels were not checked"
fi
echo "PASS: blas_kernel_check"
