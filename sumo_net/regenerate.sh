#!/usr/bin/env bash
# Regenerates lane_change.net.xml from the plain sources road.nod.xml and road.edg.xml with netconvert.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
netconvert --node-files road.nod.xml --edge-files road.edg.xml --output-file lane_change.net.xml \
  --no-turnarounds true --offset.disable-normalization true --no-internal-links true
echo "wrote $(pwd)/lane_change.net.xml"
