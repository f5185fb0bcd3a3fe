#!/bin/bash
# A real single-node SLURM on localhost (Debian's slurmctld, slurmd, munge), started for the test
# and stopped after it, runs a crackle sweep's job array (crackle sweep --slurm) with sbatch:
#   bash tests/cluster/slurm_local.sh CRACKLE_EXE SOURCE_DIR WORK_DIR
# Exit 0: the array ran and its runs equal `crackle sweep -j 1`'s byte for byte; 77 (ctest: skip)
# when SLURM is not installed or does not start within 60 s (unless CRACKLE_REQUIRE_SLURM=1, then
# 1); 1 on a wrong result. The daemons run as the user who runs the test (SlurmUser and
# SlurmdUser), root or not.
set -uo pipefail
C=$1; SRC=$2; W=$3
skip() {
  echo "slurm_local: $*"
  [ "${CRACKLE_REQUIRE_SLURM:-0}" = 1 ] && exit 1
  exit 77
}
for b in slurmctld slurmd munged sbatch squeue sinfo; do command -v $b >/dev/null || skip "$b is not installed (slurmctld slurmd slurm-client munge)"; done
me=$(id -un)
rm -rf "$W" && mkdir -p "$W"/{etc,spool/ctld,spool/d,run,log}
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
cat > "$W/etc/slurm.conf" <<CONF
ClusterName=crackletest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=$me
SlurmdUser=$me
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
StateSaveLocation=$W/spool/ctld
SlurmdSpoolDir=$W/spool/d
SlurmctldPidFile=$W/run/slurmctld.pid
SlurmdPidFile=$W/run/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$W/etc/slurm.conf
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
}
trap cleanup EXIT
# munge: its own socket and key, so that a system munged is not needed.
mkdir -p "$W/munge"
if [ -r /etc/munge/munge.key ]; then cp /etc/munge/munge.key "$W/munge/munge.key"; else dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 2>/dev/null; fi
chmod 600 "$W/munge/munge.key"
munged --force -F --key-file="$W/munge/munge.key" --socket="$W/munge/socket" --pid-file="$W/munge/pid" \
  --log-file="$W/munge/log" --seed-file="$W/munge/seed" >/dev/null 2>&1 &
pids+=($!)
sleep 1
# slurm's munge plugin finds the socket through AuthInfo.
sed -i "s|^AuthType=auth/munge|AuthType=auth/munge\nAuthInfo=socket=$W/munge/socket|" "$W/etc/slurm.conf"
sed -i "s|^CredType=cred/munge|CredType=cred/munge|" "$W/etc/slurm.conf"
t0=$(date +%s)
slurmctld -D -f "$W/etc/slurm.conf" >"$W/log/ctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$W/etc/slurm.conf" >"$W/log/d.out" 2>&1 &
pids+=($!)
up=0
for i in $(seq 1 60); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed)'; then up=1; break; fi
  sleep 1
done
if [ $up != 1 ]; then
  echo "--- slurmctld log"; tail -20 "$W/log/slurmctld.log" "$W/log/ctld.out" 2>/dev/null
  echo "--- slurmd log"; tail -20 "$W/log/slurmd.log" "$W/log/d.out" 2>/dev/null
  skip "SLURM did not start within 60 s (sinfo: $(sinfo -h 2>&1 | head -1))"
fi
echo "slurm_local: SLURM up in $(( $(date +%s) - t0 )) s: $(sinfo -h | head -1)"
args=("$SRC/scenes/ci/stretching.toml" --set breaking.m=2,4 output.force_every=200 --seeds 1..2 -q)
OMP_WAIT_POLICY=passive "$C" sweep "${args[@]}" -j 1 -o "$W/one" || exit 1
"$C" sweep "${args[@]}" --slurm --slurm-tasks 2 --slurm-time 00:10:00 -o "$W/array" || exit 1
sbatch --wait "$W/array/slurm/array.sh" || { echo "slurm_local: sbatch --wait failed"; tail -5 "$W"/array/slurm/task-*.log; exit 1; }
ok=0
for m in m=2 m=4; do for s in seed=1 seed=2; do
  for f in events.csv force.csv energy.csv; do
    cmp -s "$W/one/$m/$s/$f" "$W/array/$m/$s/$f" || { echo "slurm_local: $m/$s/$f differs"; ok=1; }
  done
done; done
ls "$W"/array/slurm/task-0.json "$W"/array/slurm/task-1.json >/dev/null || ok=1
[ $ok = 0 ] && echo "slurm_local: the job array's 4 runs equal sweep -j 1's byte for byte"
exit $ok
