#!/usr/bin/env bash
# agent probe on a trace of real SUMO and bridges, through the launch scripts: given the policy that drove the
# evaluation and the evaluation's keys, it repeats every traced action exactly (with an actuator lag, the actor blind
# to a_ego and the evaluation's lane-change shield refusing changes); without those keys, or with another policy, it
# does not; a sweep has one row per grid point with the rest of the state as traced; bad input is refused with a
# message that names it. The policy is the untrained tiny one of the fixture tiny_policy (an actuator lag of 0.2, the
# actor blind to a_ego); another policy is a committed one.
# Usage: policy_probe.sh BUILD_DIR TINY_POLICY_RUN
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
agent="$build_dir/bin/agent"
run="$(tiny_policy)"
other_policy="$root/results/policies/pasac_pidlag.lcp"

# The evaluation gives it the lane-change shield. (It brakes to a stop, so a longitudinal shield would never cut:
# tests/app/policy_probe_test.cpp covers that one.)
shield=(--set eval.lane_change_shield=true)
"$root/launch_scripts/eval.sh" --bridges 1 --no-sumo-driver --policy "p=$run/policy.lcp" --episodes 2 \
  --densities 15 --out "$tmp/eval" --set eval.trace_episodes=2 --set env.time_limit_s=15 "${shield[@]}" >"$tmp/eval.log" 2>&1 \
  || { cat "$tmp/eval.log" >&2; fail "evaluation failed"; }
trace="$tmp/eval/traces/p_d15.csv"

# Rows of episode 1 in the trace, and the probe's rows and agreement with it (largest |sent - traced|, lane changes
# as traced).
traced_rows=$(awk -F, 'NR > 1 && $1 == 1' "$trace" | wc -l)
agreement() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
           { d = $col["accel_sent_mps2"] - $col["traced_accel_mps2"]; if (d < 0) d = -d; if (d > m) m = d
             same += ($col["lane_change"] == $col["traced_lane_change"]); ++n }
           END { printf "%d %.17g %d\n", n, m, same }' "$1"
}
"$agent" probe --policy "$run/policy.lcp" --trace "$trace" --episode 1 "${shield[@]}" --out "$tmp/own.csv"
read -r rows max_diff same <<<"$(agreement "$tmp/own.csv")"
echo "own policy: $rows probed steps of $traced_rows traced rows, largest difference $max_diff, lane changes as traced $same"
[ "$rows" -eq $((traced_rows - 1)) ] || fail "probed $rows steps, the episode has $traced_rows observations"
[ "$rows" -ge 50 ] || fail "episode 1 is too short ($rows steps) to be a test"
[ "$max_diff" = 0 ] || fail "the probe does not repeat the traced accelerations (largest difference $max_diff)"
[ "$same" -eq "$rows" ] || fail "the probe repeats $same of $rows traced lane changes"
# Without --out the table goes to standard output, the summary line to standard error.
"$agent" probe --policy "$run/policy.lcp" --trace "$trace" --episode 1 "${shield[@]}" 2>/dev/null \
  | cmp -s - "$tmp/own.csv" || fail "the table on standard output differs from the --out file"
# The shield refused a lane change on some decision steps: the replay covers it.
refusals=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
                    $col["steps_to_decision"] == 0 && $col["lane_change_allowed"] == 0 { ++n } END { print n + 0 }' \
                    "$tmp/own.csv")
echo "own policy: the shield refused the lane change on $refusals decision steps"
[ "$refusals" -ge 1 ] || fail "the shield never acted: the replay does not cover it"
"$agent" probe --policy "$run/policy.lcp" --trace "$trace" --episode 1 --out "$tmp/unshielded.csv"
read -r rows max_diff same <<<"$(agreement "$tmp/unshielded.csv")"
echo "own policy without the evaluation's shield keys: largest difference $max_diff, lane changes as traced $same"
awk -v d="$max_diff" -v same="$same" -v rows="$rows" 'BEGIN { exit !(d > 0.01 || same < rows) }' \
  || fail "the probe repeats the shielded trace without the shields"

# Every episode at once: each episode's rows but its last, in trace order, all repeated.
"$agent" probe --policy "$run/policy.lcp" --trace "$trace" --all-episodes "${shield[@]}" --out "$tmp/all.csv"
read -r rows max_diff same <<<"$(agreement "$tmp/all.csv")"
all_traced=$(awk 'NR > 1' "$trace" | wc -l)
echo "all episodes: $rows probed steps of $all_traced traced rows in 2 episodes, largest difference $max_diff"
[ "$rows" -eq $((all_traced - 2)) ] && [ "$max_diff" = 0 ] && [ "$same" -eq "$rows" ] \
  || fail "--all-episodes does not repeat both episodes"
[ "$(awk -F, 'NR > 1 { print $1 }' "$tmp/all.csv" | uniq | tr '\n' ' ')" = "0 1 " ] \
  || fail "--all-episodes rows are not episode 0 then episode 1"

"$agent" probe --policy "$other_policy" --trace "$trace" --episode 1 "${shield[@]}" --out "$tmp/other.csv"
read -r rows max_diff same <<<"$(agreement "$tmp/other.csv")"
echo "other policy: largest difference $max_diff"
awk -v d="$max_diff" 'BEGIN { exit !(d > 0.01) }' || fail "another policy repeats the trace (largest difference $max_diff)"

# Sweeps of d_F0 and d_R1 at step 40 with a_ego set: one row per grid point, d_F0 outermost, the rest as traced.
"$agent" probe --policy "$run/policy.lcp" --trace "$trace" --episode 1 --step 40 --sweep d_F0=5:80:16 \
  --sweep d_R1=0:50:3 --state a_ego=0.25 --out "$tmp/sweep.csv"
# The entries the sweep leaves alone, from the trace (v_F1 d_F1 v_R1 v_F0 v_R0 d_R0 v_ego) and from each probe row.
kept=$(awk -F, 'NR > 1 && $1 == 1 && $3 == 40 { print $5","$6","$7","$9","$11","$12","$13 }' "$trace")
awk -F, -v kept="$kept" '
  NR == 1 { next }
  { ++n; want_gap = 5 + 5 * int((n - 1) / 3); want_rear = 25 * ((n - 1) % 3)
    if ($1 != 1 || $2 != 40 || $8 != want_gap || $6 != want_rear || $12 != 0.25) { print "row " n ": " $0; bad = 1 }
    if ($3","$4","$5","$7","$9","$10","$11 != kept) { print "row " n " changes an entry it does not sweep"; bad = 1 } }
  END { if (n != 48) { print n " rows, expected 16 x 3"; bad = 1 } exit bad }' "$tmp/sweep.csv" \
  || fail "the sweep's rows are not the grid over the traced state"

# agent critics on the same state: one row per grid acceleration, in order; the checkpoint's actor gives the same
# acceleration as its exported policy; the grid must lie within the acceleration range.
"$agent" critics --checkpoint "$run/checkpoints/latest.ckpt" --trace "$trace" --episode 1 --step 40 \
  --state a_ego=0.25 --accel-grid -9.8:5:38 --out "$tmp/critics.csv"
"$agent" probe --policy "$run/policy.lcp" --trace "$trace" --episode 1 --state a_ego=0.25 \
  --out "$tmp/replay_a025.csv" 2>/dev/null
actor=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["step"] == 40 { print $col["accel_actor_mps2"] }' \
  "$tmp/replay_a025.csv")
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
         { ++n; want = -9.8 + 0.4 * (n - 1); d = $col["accel_mps2"] - want; if (d < 0) d = -d
           if ($col["step"] != 40 || d > 1e-9) { print "row " n ": " $0; bad = 1 }
           if (n == 1) lambda = $col["lambda"]; else if ($col["lambda"] != lambda) { print "lambda differs"; bad = 1 }
           if ($col["q_keep"] == "" || $col["qc_keep"] == "") { print "row " n " has no Q"; bad = 1 }
           if ($col["actor_accel_mps2"] != actor) { print "actor " $col["actor_accel_mps2"] " != policy " actor; bad = 1 } }
         END { if (n != 38) { print n " rows, expected 38"; bad = 1 } exit bad }' actor="$actor" "$tmp/critics.csv" \
  || fail "the critics table is not one row per grid acceleration"

# agent critics --decisions: one row per decision step of every episode (step a multiple of 10, a lane change
# allowed), with the actor's acceleration and lane-change probability as its exported policy gives them, the
# critics' soft-greedy probability in [0, 1], one lambda, and the count on standard error.
"$agent" critics --checkpoint "$run/checkpoints/latest.ckpt" --trace "$trace" --decisions --all-episodes \
  --out "$tmp/choices.csv" 2>"$tmp/choices.log"
"$agent" probe --policy "$run/policy.lcp" --trace "$trace" --all-episodes --out "$tmp/replay_all.csv" 2>/dev/null
awk -F, 'FNR == 1 { for (i = 1; i <= NF; ++i) col[FILENAME, $i] = i; next }
         FILENAME == p { k = $col[p, "episode"] "," $col[p, "step"]
                         accel[k] = $col[p, "accel_actor_mps2"]; pc[k] = $col[p, "p_change"]; next }
         { k = $col[c, "episode"] "," $col[c, "step"]; ++n
           if ($col[c, "step"] % 10 != 0) { print "row " n " is not a decision step: " k; bad = 1 }
           if (!(k in accel)) { print "row " n ": no replayed step " k; bad = 1 }
           if ($col[c, "accel_actor_mps2"] != accel[k] || $col[c, "p_change"] != pc[k]) { print "row " n " actor differs"; bad = 1 }
           q = $col[c, "target_p_change"]; if (q < 0 || q > 1 || q == "") { print "row " n ": target " q; bad = 1 }
           if (n == 1) lambda = $col[c, "lambda"]; else if ($col[c, "lambda"] != lambda) { print "lambda differs"; bad = 1 }
           ++episodes[$col[c, "episode"]] }
         END { if (n < 4 || length(episodes) != 2) { print n " rows over " length(episodes) " episodes"; bad = 1 }
               print n > "/dev/stderr"; exit bad }' p="$tmp/replay_all.csv" c="$tmp/choices.csv" \
  "$tmp/replay_all.csv" "$tmp/choices.csv" 2>"$tmp/choices_n.txt" || { cat "$tmp/choices_n.txt" >&2; fail "the lane-choice table is wrong"; }
grep -q "^$(tail -1 "$tmp/choices_n.txt") decision steps of 2 episode(s)" "$tmp/choices.log" \
  || { cat "$tmp/choices.log" >&2; fail "the lane-choice summary does not count the rows"; }

# Bad input: each refused with a message naming it, exit status 1.
refused_by() {  # WANT SUBCOMMAND ARGS...
  local want="$1" sub="$2"; shift 2
  if "$agent" "$sub" "$@" >"$tmp/refused.log" 2>&1; then fail "accepted: $sub $*"; fi
  grep -q -- "$want" "$tmp/refused.log" || { cat "$tmp/refused.log" >&2; fail "the message for '$sub $*' does not say '$want'"; }
}
refused() { refused_by "$1" probe "${@:2}"; }
refused "no rows of episode 7" --policy "$run/policy.lcp" --trace "$trace" --episode 7
refused "unknown state entry 'gap'" --policy "$run/policy.lcp" --trace "$trace" --step 3 --sweep gap=1:2:3
refused "has steps 0 to" --policy "$run/policy.lcp" --trace "$trace" --episode 1 --step 99999 --sweep d_F0=1:2:3
refused "give it without --episode" --policy "$run/policy.lcp" --trace "$trace" --all-episodes --episode 1
refused "--sweep needs --step" --policy "$run/policy.lcp" --trace "$trace" --sweep d_F0=1:2:3
refused "only used with --sweep" --policy "$run/policy.lcp" --trace "$trace" --step 3
refused "not a finite number" --policy "$run/policy.lcp" --trace "$trace" --state v_ego=nan
refused "$tmp/eval/eval.csv: no column" --policy "$run/policy.lcp" --trace "$tmp/eval/eval.csv"
refused "shield.longitudinal_gap_m must be a finite number" --policy "$run/policy.lcp" --trace "$trace" \
  --set agent.longitudinal_shield_gap_m=-1
refused_by "outside \\[" critics --checkpoint "$run/checkpoints/latest.ckpt" --trace "$trace" --step 3 \
  --accel-grid 0:6:4
refused "wrong magic (expected .LCPOLICY." --policy "$trace" --trace "$trace"
refused_by "give it without --step and --accel-grid" critics --checkpoint "$run/checkpoints/latest.ckpt" \
  --trace "$trace" --decisions --step 3
refused_by "only used with --decisions" critics --checkpoint "$run/checkpoints/latest.ckpt" --trace "$trace" \
  --all-episodes
refused_by "--step is needed" critics --checkpoint "$run/checkpoints/latest.ckpt" --trace "$trace"
echo "policy probe test passed"
