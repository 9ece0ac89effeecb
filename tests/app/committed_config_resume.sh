#!/usr/bin/env bash
# A committed run folder's config.toml, written in the config's old layout (both shields and their training keys under
# [agent]: results/seeds/runs/recommended_s1), still trains and resumes bit for bit (real SUMO + traci_bridge through
# launch_scripts/train.sh, a tiny --set overlay, one thread):
#  1. a run of N steps straight through;
#  2. the same run stopped at the end of an episode, its folder's config.toml replaced by the committed file (the folder
#     as an older agent left it), then resumed to N steps;
# give the same resolved config.toml (the resumed run rewrites it in the new layout, [shield]), the same policy file and
# checkpoint, byte for byte, and the same episodes.
# Usage: committed_config_resume.sh BUILD_DIR
set -euo pipefail
build_dir="$1"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export LC_BUILD_DIR="$build_dir" LC_BLAS_CORE=keep
tmp="$(mktemp -d)"
trap '[ -n "${KEEP_TMP:-}" ] || rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
committed="$root/results/seeds/runs/recommended_s1/train/config.toml"
[ -f "$committed" ] || fail "no $committed"
grep -q '^longitudinal_shield_replay = "proposed"$' "$committed" || fail "$committed is not in the old layout any more"
grep -q '^\[shield\]$' "$committed" && fail "$committed already has a [shield] table"

total=600
# Small networks and buffer, learning from step 200, one thread (the same seed gives the same run), 15 s episodes.
overlay=(--set agent.learning_starts=200 --set agent.batch_size=32 --set agent.buffer_capacity=5000
         --set 'agent.actor_hidden=[32, 32]' --set 'agent.critic_hidden=[32, 32]' --set train.overlap=false
         --set train.log_every_steps=100 --set train.checkpoint_every_steps=0 --set env.time_limit_s=15)
train() {  # train LOG ARGS...: launch_scripts/train.sh with ARGS, its output in $tmp/LOG
  local log="$tmp/$1"
  shift
  "$root/launch_scripts/train.sh" --bridges 1 "$@" "${overlay[@]}" >"$log" 2>&1 || { cat "$log" >&2; fail "train.sh $*"; }
}

# 1. Straight through.
train straight.log --config "$committed" --seed 1 --runs-dir "$tmp/runs" --run-name straight --total-steps "$total"
straight="$tmp/runs/straight"
# The end of an episode between a third and two thirds of the way: the stopped run stops there.
stop="$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  $col["global_step"] >= 200 && $col["global_step"] <= 400 { print $col["global_step"]; exit }' "$straight/episodes.csv")"
[ -n "$stop" ] || fail "no episode of the straight run ended between steps 200 and 400 ($straight/episodes.csv)"
echo "the straight run ends an episode at step $stop"

# 2. Stopped at that step, its config.toml as the committed run left it, resumed.
train stopped.log --config "$committed" --seed 1 --runs-dir "$tmp/runs" --run-name stopped --total-steps "$stop"
stopped="$tmp/runs/stopped"
[ "$(tail -1 "$stopped/episodes.csv" | cut -d, -f2)" = "$stop" ] || fail "the stopped run did not end at step $stop"
cp "$committed" "$stopped/config.toml"
train resumed.log --resume "$stopped" --total-steps "$total"
grep -q "resumed .* at env step $stop," "$stopped/train.log" || fail "train.log does not record the resume at step $stop"
grep -q '^\[shield\]$' "$stopped/config.toml" || fail "the resumed run did not rewrite its config.toml in the new layout"
grep -q '^longitudinal_replay = "proposed"$' "$stopped/config.toml" || fail "config.toml lost shield.longitudinal_replay"

# The same run: the old layout resolves to the config the straight run wrote, the files byte for byte, and every episode
# (all but the wall time and the bridge's address).
cmp "$straight/config.toml" "$stopped/config.toml" || fail "the resumed run's config differs from the straight run's"
cmp "$straight/policy.lcp" "$stopped/policy.lcp" || fail "the policies differ"
cmp "$straight/checkpoints/latest.ckpt" "$stopped/checkpoints/latest.ckpt" || fail "the final checkpoints differ"
episodes() {  # episodes.csv without the columns wall_time_s and bridge
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "wall_time_s" || $i == "bridge") skip[i] = 1 }
    { line = ""; for (i = 1; i <= NF; ++i) if (!(i in skip)) line = line $i ","; print line }' "$1/episodes.csv"
}
diff <(episodes "$straight") <(episodes "$stopped") >"$tmp/episodes.diff" || { cat "$tmp/episodes.diff" >&2; fail "the episodes differ"; }
[ "$(tail -1 "$stopped/progress.csv" | cut -d, -f1)" = "$total" ] || fail "the resumed run did not reach step $total"
echo "PASS: committed_config_resume ($(($(wc -l <"$straight/episodes.csv") - 1)) episodes, stopped at step $stop)"
