# Shared by the sweep tests (sourced after tests/pipeline/lib.sh, which gives fail): a tiny sweep file and checks
# on a sweep folder. The tiny sweep: 2 configurations x 2 seeds, 2,000 steps each (a checkpoint every 500), 1
# evaluation episode of 20 s at 15 veh/km per run, plus SUMO's driver: 5 runs.

# write_tiny_sweep FILE OUT_DIR NAME: writes the sweep file.
write_tiny_sweep() {
  cat >"$1" <<TOML
[sweep]
name = "$3"
out = "$2"
[train]
bridges = 1
set = ["train.total_steps=2000", "agent.learning_starts=500", "train.checkpoint_every_steps=500",
       "train.log_every_steps=250", "env.time_limit_s=20"]
[eval]
densities = [15]
episodes = 1
bridges = 1
[[grid]]
label = "{config}"
configs = ["configs/pasac.toml", "configs/pasac_pidlag.toml"]
seeds = [1, 2]
TOML
}

# state_of OUT_DIR RUN: prints the run's state word ("" before it started).
state_of() {
  /usr/bin/python3 -c 'import json,sys
try: print(json.load(open(sys.argv[1])).get("state",""))
except FileNotFoundError: print("")' "$1/runs/$2/state.json"
}

# field_of OUT_DIR RUN KEY: prints one field of the run's state.json.
field_of() {
  /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get(sys.argv[2],""))' "$1/runs/$2/state.json" "$3"
}

# last_step OUT_DIR RUN: the last global_step in the run's progress.csv (0 before the first row).
last_step() {
  local f="$1/runs/$2/train/progress.csv"
  if [ -f "$f" ] && [ "$(wc -l <"$f")" -gt 1 ]; then tail -1 "$f" | cut -d, -f1; else echo 0; fi
}

# check_progress_once OUT_DIR RUN: every logged step appears once, in order, up to 2000.
check_progress_once() {
  local steps
  steps="$(tail -n +2 "$1/runs/$2/train/progress.csv" | cut -d, -f1 | tr '\n' ' ')"
  [ "$steps" = "250 500 750 1000 1250 1500 1750 2000 " ] || fail "$2: progress.csv steps are '$steps'"
}

# check_collected OUT_DIR: collect wrote a row per (controller, seed, density) and the summaries.
check_collected() {
  local out="$1/collected"
  [ -f "$out/eval.csv" ] && [ -f "$out/summary.csv" ] && [ -f "$out/summary.md" ] || fail "collect wrote no tables in $out"
  # the safety columns follow when the agent's evaluation writes them (sweep/README.md, collect)
  local base="controller,seed,density,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes"
  local safety=",avg_cost,avg_constraint_cost,cost_limit,shield_capped_frac,shield_cut_mean_mps2,lane_changes_refused,lane_changes_masked"
  case "$(head -1 "$out/eval.csv")" in
    "$base"|"$base$safety") ;;
    *) fail "eval.csv header: $(head -1 "$out/eval.csv")" ;;
  esac
  local rows
  rows="$(tail -n +2 "$out/eval.csv" | cut -d, -f1,2,3 | tr '\n' ' ')"
  [ "$rows" = "pasac,1,15 pasac,2,15 pasac_pidlag,1,15 pasac_pidlag,2,15 sumo,,15 " ] || fail "eval.csv rows: $rows"
}
