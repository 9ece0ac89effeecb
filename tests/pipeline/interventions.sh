#!/usr/bin/env bash
# Interventions measured and the cost that sees every crash, with real SUMO, bridges and the launch scripts:
#  1. a tiny training run with both shields and lane-change mode 512: episodes.csv has the intervention columns,
#     finite, and the longitudinal shield caps (its kept gap of 199.9 m, at 5 veh/km, caps above 3.2 m/s^2 on an
#     empty road);
#  2. its policy evaluated with eval.longitudinal_shield = policy and = off: both tables have the new columns, finite;
#     the "off" row and every one of its episodes report 0 capped steps;
#  3. a committed policy trained without the shield, with eval.longitudinal_shield = on, and SUMO's driver: the cap
#     binds (capped steps > 0); SUMO's driver has no cost limit and no shield;
#  4. a resume of run 1 whose episodes.csv has the header of before these columns: the header gains them, the old
#     rows read nan there;
#  5. env.cut_in_cost and env.collision_violates_limit with pid.cost_limit 30 at 40 veh/km (random actions collide):
#     every collided episode costs at least 30, and no episode less than its TTC cost.
# Usage: interventions.sh BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
new_train='ttc_cost,shield_capped_steps,shield_cut_mean_mps2,lane_changes_refused,lane_changes_masked'
new_episode='constraint_cost,shield_capped_steps,shield_cut_mean_mps2,lane_changes_refused,lane_changes_masked'
new_eval='avg_cost,avg_constraint_cost,cost_limit,shield_capped_frac,shield_cut_mean_mps2,lane_changes_refused,lane_changes_masked'

# check_columns FILE COLUMNS [ALLOW_NAN_COLUMN]: the header ends with COLUMNS and their every value is a finite number
# (ALLOW_NAN_COLUMN may read nan).
check_columns() {
  head -1 "$1" | grep -q ",$2\$" || fail "$1: header does not end with $2"
  awk -F, -v cols="$2" -v nan_ok="${3:-}" '
    NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; n = split(cols, names, ","); next }
    { for (k = 1; k <= n; ++k) { v = $col[names[k]]
        if (v == "nan" && names[k] == nan_ok) continue
        if (v !~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) { printf "%s line %d: %s = %s\n", FILENAME, NR, names[k], v; bad = 1 } } }
    END { exit (bad || NR < 2) }' "$1" || fail "$1: a missing, non-finite or empty value in $2"
}

# 1. Both shields, mode 512, a kept gap that binds often; learning from step 300.
"$root/launch_scripts/train.sh" --bridges 1 --runs-dir "$tmp/runs" --run-name shielded --total-steps 800 "${tiny[@]}" \
  --set agent.learning_starts=300 --set agent.lane_change_shield=true --set agent.longitudinal_shield=true \
  --set agent.longitudinal_shield_gap_m=199.9 --set env.ego_lane_change_mode=512 --set env.density_veh_per_km=5
run="$tmp/runs/shielded"
check_columns "$run/episodes.csv" "$new_train"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { capped += $col["shield_capped_steps"]; if ($col["cost"] != $col["ttc_cost"]) differ = 1 }
  END { printf "training: %d capped steps\n", capped; exit (capped == 0 || differ) }' "$run/episodes.csv" \
  || fail "no capped step in training, or a training cost other than the TTC cost with every cost key off"

# 2. Its policy with its own shield and without any.
policy="$run/policy.lcp"
for mode in policy off; do
  "$root/launch_scripts/eval.sh" --bridges 1 --no-sumo-driver --policy "p=$policy" --episodes 2 --densities 5 \
    --out "$tmp/eval_$mode" --set eval.trace_episodes=0 --set env.time_limit_s=30 \
    --set eval.longitudinal_shield=$mode >"$tmp/eval_$mode.log" 2>&1 || { cat "$tmp/eval_$mode.log"; fail "eval.sh ($mode)"; }
  check_columns "$tmp/eval_$mode/eval.csv" "$new_eval"
  check_columns "$tmp/eval_$mode/eval_episodes.csv" "$new_episode"
done
grep -q 'p: longitudinal shield on' "$tmp/eval_policy.log" || fail "policy: the policy's own shield is not on"
grep -q 'p: longitudinal shield off (eval.longitudinal_shield = off' "$tmp/eval_off.log" || fail "off: the shield is not off"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["shield_capped_frac"] != 0 { bad = 1 }
  END { exit bad }' "$tmp/eval_off/eval.csv" || fail "off: eval.csv reports capped steps"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["shield_capped_steps"] != 0 { bad = 1 }
  END { exit bad }' "$tmp/eval_off/eval_episodes.csv" || fail "off: an episode reports capped steps"
# show_rows FILE...: the new columns of eval.csv files, one line per row.
show_rows() {
  awk -F, 'FNR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
    { printf "%s %s: capped fraction %s (mean cut %s m/s^2), refused %s, masked %s, cost %s, constraint cost %s, cost limit %s\n",
             FILENAME, $col["controller"], $col["shield_capped_frac"], $col["shield_cut_mean_mps2"],
             $col["lane_changes_refused"], $col["lane_changes_masked"], $col["avg_cost"], $col["avg_constraint_cost"],
             $col["cost_limit"] }' "$@"
}
show_rows "$tmp/eval_policy/eval.csv" "$tmp/eval_off/eval.csv"

# 3. A committed policy that drives at speed, given the config's shield with a 150 m kept gap; and SUMO's driver.
"$root/launch_scripts/eval.sh" --bridges 1 --policy "c=$root/results/policies/pasac_pidlag_shield_rcoll_blind.lcp" \
  --episodes 2 --densities 18 --out "$tmp/eval_on" --set eval.trace_episodes=0 --set env.time_limit_s=30 \
  --set eval.longitudinal_shield=on --set agent.longitudinal_shield_gap_m=150 >"$tmp/eval_on.log" 2>&1 \
  || { cat "$tmp/eval_on.log"; fail "eval.sh (on)"; }
check_columns "$tmp/eval_on/eval.csv" "$new_eval" cost_limit
show_rows "$tmp/eval_on/eval.csv"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  $col["controller"] == "c" { c = 1; if (!($col["shield_capped_frac"] > 0 && $col["shield_cut_mean_mps2"] > 0)) bad = 1
                              if ($col["cost_limit"] != 0) bad = 1 }
  $col["controller"] == "sumo" { s = 1; if ($col["cost_limit"] != "nan" || $col["shield_capped_frac"] != 0 ||
                                            $col["lane_changes_masked"] != 0) bad = 1 }
  END { exit (bad || !c || !s) }' "$tmp/eval_on/eval.csv" \
  || fail "on: the cap never bound, or SUMO's row has a cost limit or a shield (eval.csv: $(cat "$tmp/eval_on/eval.csv"))"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["constraint_cost"] < $col["cost"] { bad = 1 }
  END { exit bad }' "$tmp/eval_on/eval_episodes.csv" || fail "an episode's constraint cost below its TTC cost"
grep -q '| avg cost | avg constraint cost | cost limit | shield capped |' "$tmp/eval_on/eval.md" || fail "eval.md lacks the columns"

# 4. An episodes.csv from before the intervention columns, resumed.
cut -d, -f1-14 "$run/episodes.csv" >"$tmp/old.csv"
old_rows=$(($(wc -l <"$tmp/old.csv") - 1))
cp "$tmp/old.csv" "$run/episodes.csv"
"$root/launch_scripts/train.sh" --bridges 1 --resume "$run" --total-steps 1100 >"$tmp/resume.log" 2>&1 \
  || { cat "$tmp/resume.log"; fail "resume"; }
grep -q "episodes.csv: written before its last columns existed" "$run/train.log" || fail "the resume does not say it extended episodes.csv"
head -1 "$run/episodes.csv" | grep -q ",$new_train\$" || fail "the resumed episodes.csv lacks the new columns"
awk -F, -v old="$old_rows" 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  NR - 1 <= old { if ($col["ttc_cost"] != "nan") bad = 1; next }
  { ++fresh; if ($col["ttc_cost"] == "nan") bad = 1 }
  END { printf "resume: %d old rows, %d new\n", old, fresh; exit (bad || fresh == 0) }' "$run/episodes.csv" \
  || fail "old rows without nan, or no new rows with values"

# 5. The cost that sees every crash: random actions at 40 veh/km collide.
"$root/launch_scripts/train.sh" --bridges 1 --runs-dir "$tmp/runs" --run-name crash --total-steps 1500 "${tiny[@]}" \
  --set agent.learning_starts=2000 --set env.density_veh_per_km=40 --set env.cut_in_cost=true \
  --set env.collision_violates_limit=true --set pid.cost_limit=30
[ "$(config_value "$tmp/runs/crash/config.toml" env cut_in_cost)" = true ] || fail "config.toml does not hold env.cut_in_cost"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { if ($col["cost"] < $col["ttc_cost"]) bad = 1; if ($col["cost"] > $col["ttc_cost"]) ++raised }
  $col["collided"] == 1 { ++crashes; if ($col["cost"] < 30) bad = 1 }
  END { printf "collided episodes %d, episodes costed above their TTC cost %d\n", crashes, raised; exit (bad || crashes == 0) }' \
  "$tmp/runs/crash/episodes.csv" || fail "no collision, a collided episode under the limit, or a cost under the TTC cost"
echo "interventions test passed"
