#!/usr/bin/env bash
# Installs every Debian package the project's build, runs, tests and plots use (bench/run.sh agent installs
# python3-torch, which only that benchmark and the optional torch tests need, on first use).
# Usage: launch_scripts/install_deps.sh        (needs root, or sudo)
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  sumo sumo-tools                      # the simulator, libtracicpp and python traci (references)
  libeigen3-dev libopenblas-dev        # agent networks; OpenBLAS as Eigen's BLAS backend
  libboost-dev libspdlog-dev libfmt-dev
  nlohmann-json3-dev libtoml11-dev libcli11-dev
  libgtest-dev libgmock-dev
  python3 python3-numpy python3-matplotlib   # plots (/usr/bin/python3)
  procps iproute2                      # ps, ss: used by the launch scripts
  xvfb zlib1g-dev                      # sumo-gui tests under a virtual display (label gui), their PNG reader
  clang libfuzzer-14-dev libclang-rt-14-dev  # libFuzzer targets (fuzz/)
  slurm-wlm munge                      # single-node Slurm for sweeps (sweep/slurm/local_cluster.sh, label slurm)
)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
