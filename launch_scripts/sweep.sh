#!/usr/bin/env bash
# Sweeps of trainings + evaluations (configurations x seeds), here or on a Slurm cluster; see sweep/README.md.
# Usage:
#   launch_scripts/sweep.sh run SWEEP_FILE --local N        N runs at a time on this machine; run again to continue
#   launch_scripts/sweep.sh run SWEEP_FILE --slurm [--partition P --time T --cpus-per-task C --mem M
#                                                   --max-parallel K --dry-run]   one Slurm job array
#   launch_scripts/sweep.sh status SWEEP_FILE               one line per run
#   launch_scripts/sweep.sh collect SWEEP_FILE [--out DIR] [--policies DIR]
#                                 eval.csv, summary.csv/.md (95 % bootstrap), curves, episode figures, policies
#   launch_scripts/sweep.sh list SWEEP_FILE                 the runs the file expands to
#   launch_scripts/sweep.sh check SWEEP_FILE                whether the started runs' folders match their entries
# Example: launch_scripts/sweep.sh run sweep/examples/tiny.toml --local 2
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
# The sweep package (sweep/) under Debian's Python 3.11 (tomllib, matplotlib); LC_PYTHON picks another one, e.g. on
# a cluster. The repository root on PYTHONPATH is where it finds the package, and so do the tasks it starts.
export PYTHONPATH="$root${PYTHONPATH:+:$PYTHONPATH}"
exec "${LC_PYTHON:-/usr/bin/python3}" -m sweep.sweep "$@"
