#!/usr/bin/env bash
# The main job, from a fresh machine: installs the Debian packages, builds, then starts SUMO, the bridge
# and a rollout of the environment (3 episodes, random controller, 15 veh/km), writing
# runs/rollout/steps.csv. Arguments go to launch_scripts/rollout.sh (e.g. --gui, --episodes 5).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/install_deps.sh"
"$root/launch_scripts/build.sh"
exec "$root/launch_scripts/rollout.sh" "$@"
