#!/usr/bin/env bash
# Env benchmark: steps/s of the lane-change environment seen by a client through traci_bridge, against
# the Python TraCI loop of the same step (traci_env_loop.py: individual calls and subscriptions) and plain
# sumo on the same traffic.
# Usage: bench/run.sh env [--steps 3000] [--rounds 3] [--density 15] [--seed 1] [--plain-steps 30000]
# One SUMO at a time, default sublane=false. The loops run in turn, --rounds times; each figure is the
# best round (the machine is shared, so the best round is the least disturbed one). Last line:
#   bench env: bridge_steps_per_s=X traci_ref_steps_per_s=Y traci_ref_subscribe_steps_per_s=Z plain_sumo_steps_per_s=W ratio=R
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/launch_scripts/lib.sh"

steps=3000
density=15
seed=1
plain_steps=30000
rounds=3
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift ;;
    --density) density="$2"; shift ;;
    --seed) seed="$2"; shift ;;
    --plain-steps) plain_steps="$2"; shift ;;
    --rounds) rounds="$2"; shift ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) lc_die "unknown argument $1" ;;
  esac
  shift
done

build="$(lc_build_dir)"
if [ -f "$build/build.ninja" ] || [ -f "$build/Makefile" ]; then
  cmake --build "$build" --target traci_bridge bridge_bench env_direct_bench >&2
else
  "$lc_root/launch_scripts/build.sh" >&2
fi
bin="$build/bin"
out="$lc_root/runs/bench/env"
rm -rf "$out"
mkdir -p "$out/work"
reference="$lc_root/bench/env/traci_env_loop.py"  # the same environment step in Python TraCI
/usr/bin/python3 -c "import traci" 2>/dev/null || lc_die "/usr/bin/python3 cannot import traci: install Debian's sumo-tools"

field() { echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p"; }
best() { awk -v a="$1" -v b="$2" 'BEGIN{print (a + 0 > b + 0) ? a : b}'; }

# The bridge: one SUMO, the scripted controller; every episode has the same seed and traffic.
sumo_port="$(lc_free_port)"
lc_start "$out/sumo.log" sumo -c "$lc_root/sumo_net/lane_change.sumocfg" --remote-port "$sumo_port"
sumo_pid=$lc_last_pid
lc_wait_listening "$sumo_port" "$sumo_pid" 30 sumo
bridge_port="$(lc_free_port)"
lc_start "$out/bridge.log" "$bin/traci_bridge" --sumo-port "$sumo_port" --port "$bridge_port" --work-dir "$out/work" \
  --log-level warn
bridge_pid=$lc_last_pid
lc_wait_listening "$bridge_port" "$bridge_pid" 60 traci_bridge
lc_log "bridge warm-up (SUMO port $sumo_port, bridge port $bridge_port): writes the episode's route file"
"$bin/bridge_bench" --port "$bridge_port" --steps 10 --seed "$seed" --density "$density" >/dev/null

# The same traffic for the references: the bridge episode's route file in a config of its own.
route="$(ls "$out"/work/*.rou.xml | head -1)"
[ -n "$route" ] || lc_die "the bridge wrote no route file in $out/work"
cp "$route" "$out/episode.rou.xml"
# and the SUMO --seed the bridge loads that episode with, so that the traffic drives the same way.
sumo_seed="$("$bin/env_direct_bench" --print-sumo-seed --seed "$seed" --density "$density")" ||
  lc_die "env_direct_bench --print-sumo-seed failed"
sumo -c "$lc_root/sumo_net/lane_change.sumocfg" -r "$out/episode.rou.xml" --seed "$sumo_seed" \
  --save-configuration "$out/episode.sumocfg" >/dev/null

x=0; x_step=0; y=0; z=0; d_step=0
direct_port="$(lc_free_port)"
for round in $(seq "$rounds"); do
  # (a) through the bridge
  line="$("$bin/bridge_bench" --port "$bridge_port" --steps "$steps" --seed "$seed" --density "$density")"
  echo "round $round: $line"
  x="$(best "$x" "$(field "$line" bridge_steps_per_s)")"
  x_step="$(best "$x_step" "$(field "$line" step_only_steps_per_s)")"
  # (b) the Python TraCI reference, both modes (it starts its own sumo; the bridge's SUMO idles meanwhile)
  line="$(/usr/bin/python3 "$reference" --sumocfg "$out/episode.sumocfg" --steps "$steps" 2>/dev/null | grep traci_ref_steps_per_s)"
  echo "round $round: $line"
  y="$(best "$y" "$(field "$line" traci_ref_steps_per_s)")"
  line="$(/usr/bin/python3 "$reference" --sumocfg "$out/episode.sumocfg" --steps "$steps" --subscribe 2>/dev/null |
    grep traci_ref_steps_per_s)"
  echo "round $round: $line"
  z="$(best "$z" "$(field "$line" traci_ref_steps_per_s)")"
  # the environment in process, without the bridge socket (diagnostic: what the socket hop costs)
  if [ -x "$bin/env_direct_bench" ]; then
    lc_start "$out/sumo_direct.log" sumo -c "$lc_root/sumo_net/lane_change.sumocfg" --remote-port "$direct_port"
    lc_wait_listening "$direct_port" "$lc_last_pid" 30 sumo
    line="$("$bin/env_direct_bench" --sumo-port "$direct_port" --work-dir "$out/work_direct" --steps "$steps" \
      --seed "$seed" --density "$density" 2>/dev/null | grep env_direct_steps_per_s)"
    echo "round $round: $line"
    d_step="$(best "$d_step" "$(field "$line" step_only_steps_per_s)")"
  fi
done
lc_cleanup

# (c) plain sumo on the same traffic, no TraCI: the ceiling (wall time, load included).
w=0
for round in $(seq "$rounds"); do
  t0=$(date +%s.%N)
  sumo -c "$out/episode.sumocfg" --end "$(awk -v n="$plain_steps" 'BEGIN{printf "%.1f", n*0.1}')" --no-warnings true \
    >"$out/plain_sumo.log" 2>&1
  t1=$(date +%s.%N)
  rate="$(awk -v n="$plain_steps" -v a="$t0" -v b="$t1" 'BEGIN{printf "%.1f", n/(b-a)}')"
  echo "round $round: plain_sumo_steps_per_s=$rate steps=$plain_steps"
  w="$(best "$w" "$rate")"
done
r="$(awk -v x="$x" -v y="$y" 'BEGIN{printf "%.2f", x/y}')"

echo
echo "best of $rounds rounds of $steps steps; machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores; density $density veh/km per lane, sublane=false"
printf '%-44s %12s %8s\n' "loop" "steps/s" "vs ref"
printf '%-44s %12s %8s\n' "traci_bridge + EnvClient (C++, incl. resets)" "$x" "$r"
printf '%-44s %12s %8s\n' "traci_bridge + EnvClient (steps only)" "$x_step" "$(awk -v x="$x_step" -v y="$y" 'BEGIN{printf "%.2f", x/y}')"
[ "$d_step" = 0 ] || printf '%-44s %12s %8s\n' "SumoEnvironment in process (steps only)" "$d_step" "$(awk -v x="$d_step" -v y="$y" 'BEGIN{printf "%.2f", x/y}')"
printf '%-44s %12s %8s\n' "Python TraCI reference, individual calls" "$y" "1.00"
printf '%-44s %12s %8s\n' "Python TraCI reference, subscriptions" "$z" "$(awk -v x="$z" -v y="$y" 'BEGIN{printf "%.2f", x/y}')"
printf '%-44s %12s %8s\n' "plain sumo, no TraCI (ceiling)" "$w" "$(awk -v x="$w" -v y="$y" 'BEGIN{printf "%.2f", x/y}')"
echo "bench env: bridge_steps_per_s=$x traci_ref_steps_per_s=$y traci_ref_subscribe_steps_per_s=$z plain_sumo_steps_per_s=$w ratio=$r"
