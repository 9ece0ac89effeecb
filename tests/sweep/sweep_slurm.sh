#!/usr/bin/env bash
# A tiny sweep as a Slurm job array on the single-node cluster sweep/slurm/local_cluster.sh starts (real
# slurmctld + slurmd, real SUMO, bridges, trainings, evaluations): one task is requeued while it trains and
# resumes from its checkpoint; another is cancelled, and a second `run --slurm` submits that run alone,
# which resumes too; finished runs are never run again; `collect` builds the tables.
# Usage: sweep_slurm.sh BUILD_DIR   (as root; label slurm)
source "$(dirname "${BASH_SOURCE[0]}")/../../launch_scripts/lib.sh"  # lc_free_port (its exit trap is replaced next)
source "$(dirname "${BASH_SOURCE[0]}")/../pipeline/lib.sh"
source "$root/tests/sweep/sweep_test_lib.sh"
cluster=("$root/sweep/slurm/local_cluster.sh")
state_dir="$tmp/slurm"
stop_cluster() { scancel -n lc-tinyslurm 2>/dev/null || true; "${cluster[@]}" stop --state-dir "$state_dir" >/dev/null 2>&1; }
at_exit stop_cluster
ctld_port="$(lc_free_port)"
slurmd_port="$(lc_free_port)"
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port="$(lc_free_port)"; done
"${cluster[@]}" start --state-dir "$state_dir" --ports "$ctld_port,$slurmd_port" || fail "the local cluster did not start"
eval "$("${cluster[@]}" env --state-dir "$state_dir")"
out="$tmp/sweep"
file="$tmp/tiny.toml"
write_tiny_sweep "$file" "$out" tinyslurm
sweep() { "$root/launch_scripts/sweep.sh" "$@"; }
queued() { squeue -h -r -n lc-tinyslurm -o %i | wc -l; }

# wait_queue_empty SECONDS: waits until none of the sweep's tasks is in Slurm's queue.
wait_queue_empty() {
  local deadline=$((SECONDS + $1))
  while [ "$(queued)" -gt 0 ]; do
    [ $SECONDS -lt $deadline ] || { squeue; sweep status "$file" || true; fail "the job array did not finish in $1 s"; }
    sleep 2
  done
}

# 1. --dry-run prints the batch script and submits nothing.
dry="$(sweep run "$file" --slurm --cpus-per-task 1 --time 30:00 --dry-run)"
for want in "#SBATCH --array=0-4" "#SBATCH --requeue" "#SBATCH --cpus-per-task=1" "#SBATCH --time=30:00" \
            "#SBATCH --signal=B:USR1@120" "scontrol requeue"; do
  grep -qF -- "$want" <<<"$dry" || fail "the batch script lacks '$want':"$'\n'"$dry"
done
[ "$(queued)" = 0 ] || fail "--dry-run submitted a job"

# 2. Submit all 5 runs, 2 at a time (1 CPU each on the 2-CPU node).
sweep run "$file" --slurm --cpus-per-task 1 | tee "$tmp/submit1.log"
job="$(grep -o 'submitted job array [0-9]*' "$tmp/submit1.log" | grep -o '[0-9]*$')"
[ -n "$job" ] || fail "no job id in the submit output"
grep -qx pasac_s1 <(sed -n 1p "$out"/slurm/array_*.runs) || fail "array index 0 is not pasac_s1"

# 3. Requeue task 0 (pasac_s1) and cancel task 1 (pasac_s2) once both are past their first checkpoint.
deadline=$((SECONDS + 300))
until [ "$(last_step "$out" pasac_s1)" -ge 750 ] && [ "$(last_step "$out" pasac_s2)" -ge 750 ]; do
  [ $SECONDS -lt $deadline ] || { squeue; cat "$out"/slurm/logs/* >&2 || true; fail "tasks 0 and 1 did not reach step 750"; }
  sleep 0.5
done
scontrol requeue "${job}_0" || fail "scontrol requeue ${job}_0 failed"
scancel "${job}_1" || fail "scancel ${job}_1 failed"
echo "requeued ${job}_0 at step $(last_step "$out" pasac_s1), cancelled ${job}_1 at step $(last_step "$out" pasac_s2)"
wait_queue_empty 600

for r in pasac_s1 pasac_pidlag_s1 pasac_pidlag_s2 sumo; do
  [ "$(state_of "$out" $r)" = done ] || { cat "$out/runs/$r/task.log" >&2; fail "$r: state '$(state_of "$out" $r)' (want done)"; }
done
grep -q "resuming the training from" "$out/runs/pasac_s1/task.log" || fail "the requeued pasac_s1 did not resume"
grep -q "resumed .*latest.ckpt at env step [1-9]" "$out/runs/pasac_s1/task.log" || fail "pasac_s1: the agent did not resume"
grep -q "restart 1: run pasac_s1" "$out/slurm/logs/${job}_0.out" || fail "task ${job}_0 did not run a second time"
[ "$(state_of "$out" pasac_s2)" != done ] || fail "the cancelled pasac_s2 is done"
status_out="$(sweep status "$file" || true)"
echo "$status_out"
grep -q "^pasac_s2 .*interrupted" <<<"$status_out" || fail "status does not show the cancelled pasac_s2 as interrupted"
pgrep -af "$out" | grep -v "pgrep" && fail "processes of finished tasks are still running"

# 4. A second submission holds the cancelled run alone; it resumes; nothing else runs again.
before="$(cat "$out"/runs/{pasac_s1,pasac_pidlag_s1,pasac_pidlag_s2,sumo}/state.json | md5sum)"
sweep run "$file" --slurm --cpus-per-task 1 | tee "$tmp/submit2.log"
grep -q "1 tasks: pasac_s2)" "$tmp/submit2.log" || fail "the second submission is not pasac_s2 alone"
wait_queue_empty 300
[ "$(state_of "$out" pasac_s2)" = done ] || { cat "$out/runs/pasac_s2/task.log" >&2; fail "pasac_s2 did not finish"; }
grep -q "resuming the training from" "$out/runs/pasac_s2/task.log" || fail "pasac_s2 did not resume from its checkpoint"
[ "$(cat "$out"/runs/{pasac_s1,pasac_pidlag_s1,pasac_pidlag_s2,sumo}/state.json | md5sum)" = "$before" ] \
  || fail "the second submission changed finished runs"
for r in pasac_s1 pasac_s2 pasac_pidlag_s1 pasac_pidlag_s2; do check_progress_once "$out" $r; done
sweep status "$file" >/dev/null || fail "status of the finished sweep exits non-zero"

# 5. collect
sweep collect "$file" >"$tmp/collect.log" 2>&1 || { cat "$tmp/collect.log" >&2; fail "collect failed"; }
check_collected "$out"
echo "PASS: Slurm sweep finished after a requeue and a cancel; collect wrote $(ls "$out/collected" | tr '\n' ' ')"
