#!/usr/bin/env bash
# A tiny sweep with `sweep.sh run --local 2` (real SUMO, bridges, trainings and evaluations), stopped by
# SIGINT (what Ctrl-C sends) while two runs train: both save a checkpoint and are left "interrupted"; a
# second `run` resumes them from their checkpoints, never repeats a finished run, and `collect` builds
# the tables.
# Usage: sweep_local.sh BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../pipeline/lib.sh"
source "$root/tests/sweep/sweep_test_lib.sh"
runner=""
at_exit '[ -z "$runner" ] || kill -INT "$runner" 2>/dev/null || true; wait 2>/dev/null || true'
out="$tmp/sweep"
file="$tmp/tiny.toml"
write_tiny_sweep "$file" "$out" tinylocal
sweep() { "$root/launch_scripts/sweep.sh" "$@"; }

# 1. Start, and stop with SIGINT once the first two runs are past their first checkpoint.
"$root/launch_scripts/sweep.sh" run "$file" --local 2 >"$tmp/run1.log" 2>&1 &
runner=$!
deadline=$((SECONDS + 240))
until [ "$(last_step "$out" pasac_s1)" -ge 750 ] && [ "$(last_step "$out" pasac_s2)" -ge 750 ]; do
  [ $SECONDS -lt $deadline ] || { cat "$tmp/run1.log" >&2; fail "the first runs did not reach step 750"; }
  kill -0 "$runner" 2>/dev/null || { cat "$tmp/run1.log" >&2; fail "sweep run ended before the stop"; }
  sleep 0.5
done
kill -INT "$runner"
code=0; wait "$runner" || code=$?
runner=""
[ "$code" = 130 ] || { cat "$tmp/run1.log" >&2; fail "an interrupted sweep run exits with 130, got $code"; }
for r in pasac_s1 pasac_s2; do
  [ "$(state_of "$out" $r)" = interrupted ] || fail "$r: state '$(state_of "$out" $r)' after SIGINT (want interrupted)"
  [ -f "$out/runs/$r/train/checkpoints/latest.ckpt" ] || fail "$r: no checkpoint after SIGINT"
done
for r in pasac_pidlag_s1 pasac_pidlag_s2 sumo; do
  [ -z "$(state_of "$out" $r)" ] || fail "$r started after the stop (state $(state_of "$out" $r))"
done
pgrep -f "tinylocal|$out" >/dev/null && fail "processes of the stopped sweep are still running: $(pgrep -af "$out")"
status_out="$(sweep status "$file" || true)"
echo "$status_out"
grep -q "^pasac_s1 .*interrupted" <<<"$status_out" || fail "status does not show pasac_s1 interrupted"
grep -q "^pasac_pidlag_s1 .*pending" <<<"$status_out" || fail "status does not show pasac_pidlag_s1 pending"
interrupted_at="$(last_step "$out" pasac_s1)"

# 2. Continue: the stopped runs resume from their checkpoints, the rest run, all finish.
sweep run "$file" --local 2 >"$tmp/run2.log" 2>&1 || { cat "$tmp/run2.log" >&2; fail "the second run failed"; }
for r in pasac_s1 pasac_s2 pasac_pidlag_s1 pasac_pidlag_s2 sumo; do
  [ "$(state_of "$out" $r)" = done ] || fail "$r: state '$(state_of "$out" $r)' after the second run"
done
for r in pasac_s1 pasac_s2; do
  grep -q "resuming the training from" "$out/runs/$r/task.log" || fail "$r did not resume from its checkpoint"
  grep -q "resumed .*latest.ckpt at env step [1-9]" "$out/runs/$r/task.log" || fail "$r: the agent did not resume"
  [ "$(field_of "$out" $r attempts)" = 2 ] || fail "$r: attempts $(field_of "$out" $r attempts), want 2"
done
for r in pasac_s1 pasac_s2 pasac_pidlag_s1 pasac_pidlag_s2; do check_progress_once "$out" $r; done
echo "pasac_s1 stopped at step $interrupted_at, resumed and finished"

# 3. A third run finds nothing to do and changes nothing.
before="$(cat "$out"/runs/*/state.json | md5sum)"
sweep run "$file" --local 2 >"$tmp/run3.log" 2>&1 || fail "a run of a finished sweep failed"
grep -q "5 done already, 0 to run" "$tmp/run3.log" || { cat "$tmp/run3.log" >&2; fail "a finished sweep ran again"; }
[ "$(cat "$out"/runs/*/state.json | md5sum)" = "$before" ] || fail "a run of a finished sweep changed run states"
sweep status "$file" >/dev/null || fail "status of a finished sweep exits non-zero"

# 4. collect, with each run's policy copied out under its label and seed
sweep collect "$file" --policies "$tmp/policies" >"$tmp/collect.log" 2>&1 \
  || { cat "$tmp/collect.log" >&2; fail "collect failed"; }
check_collected "$out"
[ "$(ls "$tmp/policies" | tr '\n' ' ')" = "pasac_pidlag_s1.lcp pasac_pidlag_s2.lcp pasac_s1.lcp pasac_s2.lcp " ] \
  || fail "collect --policies wrote: $(ls "$tmp/policies" | tr '\n' ' ')"
for r in pasac_s1 pasac_s2 pasac_pidlag_s1 pasac_pidlag_s2; do
  cmp -s "$out/runs/$r/train/policy.lcp" "$tmp/policies/$r.lcp" || fail "$tmp/policies/$r.lcp is not $r's policy"
done
echo "PASS: interrupted sweep resumed and finished; collect wrote $(ls "$out/collected" | tr '\n' ' ')"
