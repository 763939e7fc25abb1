#!/usr/bin/env bash
# Integration test: a real single-node Slurm on localhost runs a small sweep as an array of 4
# tasks; merge must hold every job exactly once. Brings up munged, slurmctld and slurmd with a
# generated configuration in a scratch folder and tears them down on exit.
#   slurm_sweep_test.sh ARMSCYE_SWEEP FAKE_EPISODE WORK_DIR
# Exit 77 (CTest skip) when not root or Slurm / munge are not installed.
set -euo pipefail
sweep=$1
episode=$2
work=$3

if [ "$(id -u)" != 0 ]; then
  echo "skip: needs root to start slurmctld, slurmd and munged"
  exit 77
fi
for prog in munged mungekey slurmctld slurmd sbatch squeue sinfo; do
  if ! command -v "$prog" >/dev/null 2>&1; then
    echo "skip: $prog not installed (Debian packages slurm-wlm and munge)"
    exit 77
  fi
done

rm -rf "$work"
mkdir -p "$work"/{state,spool,munge}
chmod 711 "$work/munge"
pids=()
teardown() {
  local rc=$?
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[$i]}" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    wait "$pid" 2>/dev/null || true
  done
  if [ "$rc" != 0 ] && [ "$rc" != 77 ]; then
    for log in slurmctld.log slurmd.log munged.log; do
      echo "== $log"
      tail -n 30 "$work/$log" 2>/dev/null || true
    done
  fi
  exit "$rc"
}
trap teardown EXIT

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
  local limit=$1 what=$2
  shift 2
  for ((t = 0; t < limit * 10; t++)); do
    if "$@" >/dev/null 2>&1; then
      return 0
    fi
    sleep 0.1
  done
  echo "FAIL: timed out after ${limit}s waiting for $what" >&2
  return 1
}

# munge: a fresh key and its own socket, so a system munged (if any) is left alone.
mungekey --create --keyfile="$work/munge/munge.key" --bits=1024
munged --foreground --force --key-file="$work/munge/munge.key" \
  --socket="$work/munge/munge.socket" --pid-file="$work/munge/munged.pid" \
  --seed-file="$work/munge/munged.seed" --log-file="$work/munged.log" >>"$work/munged.log" 2>&1 &
pids+=($!)
wait_for 10 "munged's socket" test -S "$work/munge/munge.socket"

# Two free ports (another run of this test may hold others at the same time).
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
ports=()
for ((p = 20000 + $$ % 20000; ${#ports[@]} < 2; p++)); do
  if port_free "$p"; then
    ports+=("$p")
  fi
done

host=$(hostname -s)
export SLURM_CONF=$work/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=armscye-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=2 RealMemory=512 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" >>"$work/slurmctld.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >>"$work/slurmd.log" 2>&1 &
pids+=($!)
node_idle() { sinfo -h -N -o %t | grep -qx idle; }
wait_for 30 "the node to be idle" node_idle

# A small sweep: 3 x 2 values x 2 repeats = 12 jobs over 4 array tasks.
cat >"$work/base.yaml" <<EOF
seed: 0
fake:
  sleep_s: 0.1
EOF
cat >"$work/spec.yaml" <<EOF
base: base.yaml
repeats: 2
episode_timeout_s: 30
axes:
  - {key: posture.elbow_angle_deg, values: [0, 45, 90]}
  - {key: interactive.stretch, values: [true, false]}
EOF
"$sweep" submit --spec "$work/spec.yaml" --out "$work/out" --tasks 4 --episode "$episode"
queue_empty() { [ -z "$(squeue -h -o %i)" ]; }
wait_for 60 "the array job to finish" queue_empty

shards=$(ls "$work/out"/results.shard-*-of-4.jsonl | wc -l)
if [ "$shards" != 4 ]; then
  echo "FAIL: expected 4 shard result files, found $shards" >&2
  cat "$work/out"/slurm/*.out >&2 || true
  exit 1
fi
"$sweep" merge "$work/out"
lines=$(wc -l <"$work/out/results.jsonl")
unique=$(grep -o '"job_id":"[0-9a-f]*"' "$work/out/results.jsonl" | sort -u | wc -l)
if [ "$lines" != 12 ] || [ "$unique" != 12 ]; then
  echo "FAIL: expected 12 jobs once each, got $lines lines with $unique distinct job IDs" >&2
  exit 1
fi
if grep -v '"label":"success"' "$work/out/results.jsonl"; then
  echo "FAIL: a job did not succeed (lines above)" >&2
  exit 1
fi
echo "PASS: 4 array tasks, 12 jobs merged, each exactly once"
