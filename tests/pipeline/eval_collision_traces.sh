#!/usr/bin/env bash
# Evaluation traces of collisions, with real SUMO, bridges and the launch scripts: the untrained tiny policy (the
# fixture tiny_policy) runs into its leader within seconds; with a time limit of 7.5 s some of its episodes end in
# a collision and some do not. With eval.trace_episodes=1 the trace holds episode 0 and every episode that ended
# in a collision (eval_episodes.csv), and nothing else; with eval.trace_collisions=false it holds episode 0 alone.
# Usage: eval_collision_traces.sh BUILD_DIR TINY_POLICY_RUN
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
policy="$(tiny_policy)/policy.lcp"

# Episodes of one (controller, density) in a trace, as a sorted list.
traced() { awk -F, 'NR > 1 && !seen[$1]++ { print $1 }' "$1" | sort -n | tr '\n' ' '; }
# Episodes the evaluation recorded as collided, and episode 0, as a sorted list.
expected() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
           $col["episode"] == 0 || $col["collided"] == 1 { print $col["episode"] }' "$1" | sort -n | tr '\n' ' '
}

for traced_collisions in true false; do
  out="$tmp/eval_$traced_collisions"
  "$root/launch_scripts/eval.sh" --bridges 2 --no-sumo-driver --policy "u=$policy" --episodes 8 --densities 10 \
    --out "$out" --set eval.trace_episodes=1 --set eval.trace_collisions=$traced_collisions \
    --set env.time_limit_s=7.5 >"$out.log" 2>&1 || { cat "$out.log" >&2; fail "evaluation failed"; }
  collided=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next } $col["collided"] == 1 { ++n }
                      END { print n + 0 }' "$out/eval_episodes.csv")
  got="$(traced "$out/traces/u_d10.csv")"
  if [ "$traced_collisions" = true ]; then
    want="$(expected "$out/eval_episodes.csv")"
    [ "$collided" -ge 1 ] && [ "$collided" -le 6 ] \
      || fail "$collided of 8 episodes collided: the test needs episodes after the first of both kinds"
  else
    want="0 "
  fi
  echo "trace_collisions=$traced_collisions: $collided collided episodes, traced episodes: $got"
  [ "$got" = "$want" ] || fail "trace_collisions=$traced_collisions: traced episodes '$got', expected '$want'"
done
# A traced collision episode ends with its collision step.
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
         { last[$col["episode"]] = $col["collided"] }
         END { for (e in last) if (e != 0 && last[e] != 1) { print "episode " e " does not end in a collision"; bad = 1 }
               exit bad }' "$tmp/eval_true/traces/u_d10.csv" || fail "a traced collision episode is cut short"
echo "eval collision traces test passed"
