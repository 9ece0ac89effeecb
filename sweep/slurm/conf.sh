# shellcheck shell=bash
# Writes the slurm.conf of a single-node cluster on this machine (source it; needs bash). Every path in it is
# inside the state directory; sweep/slurm/README.md explains each setting.

# lcs_write_conf DIR CTLD_PORT SLURMD_PORT: writes DIR/slurm.conf for this host (node hostname -s, nproc CPUs,
# 95 % of MemTotal) and creates its spool and log directories.
lcs_write_conf() {
  local dir="$1" ctld_port="$2" slurmd_port="$3" node cpus mem_total_kb real_memory_mb
  node="$(hostname -s)"
  cpus="$(nproc)"
  mem_total_kb="$(awk '/^MemTotal:/ {print $2}' /proc/meminfo)"
  real_memory_mb=$((mem_total_kb / 1024 * 95 / 100))   # slurmd drains a node that has less than this
  mkdir -p "$dir/spool/slurmctld" "$dir/spool/slurmd" "$dir/log" "$dir/run"
  cat >"$dir/slurm.conf.new" <<EOF
# Single-node Slurm cluster written by sweep/slurm/local_cluster.sh (regenerated on every start).
ClusterName=lc
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# A requeued job waits cred_expire s before it runs again (default 120).
AuthInfo=cred_expire=10
MpiDefault=none
SwitchType=switch/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
# Scheduling passes every 5 s (backfill) and 10 s (main): a requeued job starts soon after it may.
SchedulerParameters=bf_interval=5,sched_interval=10
MailProg=/bin/true
StateSaveLocation=$dir/spool/slurmctld
SlurmdSpoolDir=$dir/spool/slurmd
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# Finished jobs stay visible to squeue/scontrol for 60 s.
MinJobAge=60
# SIGTERM, then 30 s for the job to checkpoint, then SIGKILL (scancel, time limit, requeue).
KillWait=30
JobRequeue=1
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$real_memory_mb State=UNKNOWN
PartitionName=lc Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$dir/slurm.conf.new" "$dir/slurm.conf"
}

# lcs_conf_value DIR KEY: prints KEY's value from DIR/slurm.conf (empty when absent).
lcs_conf_value() {
  sed -n "s/^$2=//p" "$1/slurm.conf" 2>/dev/null | head -1
}
