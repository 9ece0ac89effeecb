#!/usr/bin/env bash
# The main job, from a fresh machine: installs the Debian packages, builds, then trains PASAC-PIDLag with
# the paper's settings (400,000 steps at 15 veh/km) through launch_scripts/train.sh: SUMO + traci_bridge +
# agent, run folder runs/pasac_pidlag_s1/. Arguments go to train.sh, e.g. --quick (20,000 steps), --gui,
# --algorithm pasac, --resume runs/pasac_pidlag_s1.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/install_deps.sh"
"$root/launch_scripts/build.sh" --programs   # the tests build with launch_scripts/test.sh
exec "$root/launch_scripts/train.sh" "$@"
