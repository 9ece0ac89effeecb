#!/usr/bin/env bash
# launch_scripts/watch.sh against a training run, with real processes under Xvfb: a tiny run trains and
# saves a policy; watch.sh (its own sumo-gui + bridge) loads it and drives episodes; the run is resumed in
# the background and saves newer checkpoints and a newer policy, which the watcher loads between episodes.
# The watcher leaves the run folder untouched. Usage: watch_picks_up_policy.sh BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../pipeline/lib.sh"
xvfb_pid="" watch_pid="" train_pid=""
at_exit 'stop "$xvfb_pid"'
at_exit 'stop "$train_pid"; stop "$watch_pid"'  # (the last added runs first)
fail() {
  echo "FAIL: $*" >&2
  echo "--- watcher log:" >&2; tail -n 30 "$tmp/watch.log" >&2 || true
  exit 1
}
# wait_for_line PATTERN FILE TIMEOUT_S: waits until a line of FILE matches PATTERN (grep -E).
wait_for_line() {
  local i
  for ((i = 0; i < $3 * 10; i++)); do
    grep -qE "$1" "$2" 2>/dev/null && return 0
    [ -n "$watch_pid" ] && ! kill -0 "$watch_pid" 2>/dev/null && fail "watch.sh exited while waiting for '$1'"
    sleep 0.1
  done
  fail "no line matching '$1' in $2 within $3 s"
}

# A display of our own: the first free number from 90 on.
for n in $(seq 90 249); do
  { [ -e "/tmp/.X11-unix/X$n" ] || [ -e "/tmp/.X$n-lock" ]; } && continue
  Xvfb ":$n" -screen 0 1280x800x24 -nolisten tcp >"$tmp/xvfb.log" 2>&1 &
  xvfb_pid=$!
  for ((i = 0; i < 100; i++)); do [ -e "/tmp/.X11-unix/X$n" ] && break; kill -0 "$xvfb_pid" 2>/dev/null || break; sleep 0.1; done
  [ -e "/tmp/.X11-unix/X$n" ] && kill -0 "$xvfb_pid" 2>/dev/null && break
  stop "$xvfb_pid"; xvfb_pid=""
done
[ -n "$xvfb_pid" ] || fail "could not start Xvfb (Debian package xvfb)"
export DISPLAY=":$n"

run="$tmp/runs/tiny"
"$root/launch_scripts/train.sh" --runs-dir "$tmp/runs" --run-name tiny --total-steps 600 "${tiny[@]}" \
  --set train.checkpoint_every_steps=500 >"$tmp/train1.log" 2>&1 \
  || { tail -n 20 "$tmp/train1.log" >&2; fail "the first training run failed"; }
[ -s "$run/policy.lcp" ] || fail "the training run left no policy.lcp"
find "$run" -type f | sort >"$tmp/files_before"

"$root/launch_scripts/watch.sh" "$run" --delay 0 --time-limit-s 4 --density 10 --seed 11 --logs "$tmp/watch_logs" \
  -- --time-to-teleport -1 >"$tmp/watch.log" 2>&1 &
watch_pid=$!
wait_for_line "loaded policy from .*tiny/policy.lcp" "$tmp/watch.log" 60
wait_for_line "episode 1 \(seed 11\): [0-9]+ steps" "$tmp/watch.log" 60
grep -q "gui view on" "$tmp/watch_logs/stack/bridge.log" || fail "the watcher's bridge runs without --gui-view"
# The delay and the SUMO options after -- go to every load, not only to sumo-gui's command line.
bridge_cmdline="$(tr '\0' ' ' <"/proc/$(cat "$tmp/watch_logs/stack/bridge.pid")/cmdline")"
for arg in --gui-view --sumo-arg=--delay --sumo-arg=0 --sumo-arg=--time-to-teleport --sumo-arg=-1; do
  [[ " $bridge_cmdline " == *" $arg "* ]] || fail "the watcher's bridge was started without $arg: $bridge_cmdline"
done
sumo_cmdline="$(tr '\0' ' ' <"/proc/$(cat "$tmp/watch_logs/stack/sumo.pid")/cmdline")"
[[ "$sumo_cmdline" == *"sumo-gui "*" --delay 0 "*"--time-to-teleport -1"* ]] || fail "sumo-gui's command line: $sumo_cmdline"

# The run goes on (resumed in the background): checkpoints at step 1000 and 1100 and a new policy.lcp.
"$root/launch_scripts/train.sh" --resume "$run" --total-steps 1100 >"$tmp/train2.log" 2>&1 &
train_pid=$!
wait_for_line "loaded a newer policy from .*tiny/(policy.lcp|checkpoints/(step_[0-9]+|latest).ckpt)" "$tmp/watch.log" 120
wait "$train_pid" || { tail -n 20 "$tmp/train2.log" >&2; fail "the resumed training run failed"; }
train_pid=""
# Its final policy is picked up too (it may already have been the first newer one).
wait_for_line "loaded a newer policy from .*tiny/policy.lcp" "$tmp/watch.log" 60
first="$(grep -n 'loaded policy from' "$tmp/watch.log" | head -1 | cut -d: -f1)"
newer="$(grep -n 'loaded a newer policy from' "$tmp/watch.log" | head -1 | cut -d: -f1)"
[ "$first" -lt "$newer" ] || fail "the newer policy was logged before the first one"
grep -q "Error" "$tmp/watch_logs/stack/sumo.log" && fail "sumo-gui reported an error: $(grep -m1 Error "$tmp/watch_logs/stack/sumo.log")"

stop "$watch_pid"; watch_pid=""
# Read-only: every file the watcher could have left is absent; the run's own files are the trainer's.
find "$run" -type f | sort >"$tmp/files_after"
if comm -13 "$tmp/files_before" "$tmp/files_after" | grep -vE '/checkpoints/(step_000001000|latest)\.ckpt$|/(progress|episodes)\.csv$|/train\.log$|/stack1/'; then
  fail "files above appeared in the run folder that the trainer does not write"
fi
grep -E 'loaded|episode [0-9]+ \(seed' "$tmp/watch.log" | head -n 12
echo "watch test passed"
