#!/usr/bin/env bash
# PASAC-PIDLag gradient steps/s of agent_core against the same step in PyTorch (torch_pasac_step.py, Debian's
# python3-torch, installed on first use), one thread each, in the same run; then the resident memory of an
# agent with a full 1e6-transition replay buffer.
# usage: bench/agent/run.sh [--rounds N] [--updates N]   (build dir: $LC_BUILD_DIR, default <repo>/build)
# Last line (median rounds): bench agent: agent_updates_per_s=X torch_updates_per_s=Y ratio=R rss_mb_full_buffer=M
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${LC_BUILD_DIR:-$repo/build}"
rounds=5
updates=300
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --updates) updates="$2"; shift 2 ;;
    *) echo "usage: bench/agent/run.sh [--rounds N] [--updates N]" >&2; exit 2 ;;
  esac
done
reference="$here/torch_pasac_step.py"  # the same step in PyTorch (Debian's python3-torch)
# PyTorch is needed by this benchmark only: install Debian's python3-torch on first use.
if ! /usr/bin/python3 -c "import torch" 2>/dev/null; then
  echo "bench agent: /usr/bin/python3 cannot import torch, which the PyTorch reference needs;" \
    "installing Debian's python3-torch with apt-get (once; several hundred MB)" >&2
  sudo=()
  [[ "$(id -u)" -eq 0 ]] || sudo=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  if ! "${sudo[@]}" apt-get install -y --no-install-recommends python3-torch; then
    "${sudo[@]}" apt-get update && "${sudo[@]}" apt-get install -y --no-install-recommends python3-torch ||
      { echo "bench agent: apt-get could not install python3-torch; install it (apt-get install python3-torch) and run again" >&2; exit 1; }
  fi
  /usr/bin/python3 -c "import torch" ||
    { echo "bench agent: python3-torch is installed but /usr/bin/python3 still cannot import torch (see the error above)" >&2; exit 1; }
fi
if [[ ! -f "$build/build.ninja" && ! -f "$build/Makefile" ]]; then
  cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" --target agent_update_bench >/dev/null
bench="$build/bench/agent/agent_update_bench"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
# field NAME LINE: the number after NAME= in LINE; ratio A B: A / B with two decimals.
field() { sed -n "s/.*$1=\([0-9.]*\).*/\1/p" <<<"$2"; }
ratio() { awk -v a="$1" -v t="$2" 'BEGIN { printf "%.2f", a / t }'; }

# Both programs run on the same OpenBLAS kernels: the agent's choice (agent/platform/blas_kernel.hpp: AVX-512
# kernels where OpenBLAS would run AVX2 ones, unless LC_BLAS_CORE=keep), and PyTorch (Debian's, on the same
# libopenblas) gets that OPENBLAS_CORETYPE too. One more pair at the end runs both on the kernels the
# environment selects (LC_BLAS_CORE=keep), for information.
core="$("$bench" --updates 5 | sed -n 's/.*blas_core=\([A-Za-z0-9]*\).*/\1/p')"  # a name, not a number
echo "OpenBLAS kernels: ${core:-unknown} (environment: OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}, LC_BLAS_CORE=${LC_BLAS_CORE:-auto})"
torch_env=(env)
[[ -n "$core" ]] && torch_env=(env "OPENBLAS_CORETYPE=$core")

# Alternate the two programs round by round; keep every round's rate, and each one's best.
best_agent=0
best_torch=0
all_agent=()
all_torch=()
for ((r = 1; r <= rounds; ++r)); do
  line="$("$bench" --updates "$updates")"
  echo "round $r agent: $line"
  a="$(field agent_updates_per_s "$line")"
  line="$("${torch_env[@]}" /usr/bin/python3 "$reference" --threads 1 --updates "$updates")"
  echo "round $r torch: $line"
  t="$(field torch_pasac_updates_per_s "$line")"
  all_agent+=("$a")
  all_torch+=("$t")
  best_agent="$(awk -v x="$a" -v y="$best_agent" 'BEGIN { print (x > y) ? x : y }')"
  best_torch="$(awk -v x="$t" -v y="$best_torch" 'BEGIN { print (x > y) ? x : y }')"
done
keep_agent="$(LC_BLAS_CORE=keep "$bench" --updates "$updates")"
keep_torch="$(/usr/bin/python3 "$reference" --threads 1 --updates "$updates")"
ka="$(field agent_updates_per_s "$keep_agent")"
kt="$(field torch_pasac_updates_per_s "$keep_torch")"
echo "both on the environment's kernels (information): agent: $keep_agent"
echo "both on the environment's kernels (information): torch: $keep_torch"
echo "both on the environment's kernels (information): ratio=$(ratio "$ka" "$kt")"
mem_line="$("$bench" --fill-buffer)"
echo "full buffer: $mem_line"
rss="$(field rss_mb_full_buffer "$mem_line")"
# The figure is the median round of each program: what a long training run sustains. PyTorch's rounds
# spread far more than the agent's (its step allocates and page-faults, the agent's allocates nothing), so a
# best round measures its luckiest burst; that ratio is printed too.
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
med_agent="$(median "${all_agent[@]}")"
med_torch="$(median "${all_torch[@]}")"
echo "best rounds of $rounds: agent_updates_per_s=$best_agent torch_updates_per_s=$best_torch ratio=$(ratio "$best_agent" "$best_torch")"
echo "spread over $rounds rounds: agent $(printf '%s\n' "${all_agent[@]}" | sort -g | sed -n '1p;$p' | paste -sd-) torch $(printf '%s\n' "${all_torch[@]}" | sort -g | sed -n '1p;$p' | paste -sd-) updates/s"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc --all) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "bench agent: agent_updates_per_s=$med_agent torch_updates_per_s=$med_torch ratio=$(ratio "$med_agent" "$med_torch") rss_mb_full_buffer=$rss"
