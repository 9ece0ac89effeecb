#!/usr/bin/env bash
# One agent update written by agent_step_dump, checked by torch_step_check.py (PyTorch autograd).
# usage: run_check.sh DUMP_TOOL CHECK_SCRIPT WORK_DIR PERTURB [agent_step_dump options...]
#   PERTURB: "-" for the plain check, else an array name for the check's self-test (--perturb).
# Exit status: the check's (77 when /usr/bin/python3 cannot import torch: the test is skipped).
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: run_check.sh DUMP_TOOL CHECK_SCRIPT WORK_DIR PERTURB [dump options...]" >&2; exit 2; }
tool="$1" check="$2" work="$3" perturb="$4"
shift 4
rm -rf "$work"
"$tool" --out "$work" "$@"
if [ "$perturb" = "-" ]; then
  exec /usr/bin/python3 "$check" "$work"
fi
exec /usr/bin/python3 "$check" "$work" --perturb "$perturb"
