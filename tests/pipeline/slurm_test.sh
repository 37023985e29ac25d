#!/usr/bin/env bash
# Makefile.eval `slurm` on a real single-node Slurm cluster (issue 15 bar):
# munged, slurmctld and slurmd from Debian's packages, configured in TMP_DIR
# and started by this test (ports 16817/16818), then
#   (a) the reduced demo manifest through Slurm gives byte-identical outputs
#       to the local `make -j2` run;
#   (b) a run with one array task cancelled mid-run leaves no tables; the
#       re-submission submits only the incomplete GT shards and then gives
#       byte-identical outputs too.
# Everything the test started is stopped at exit. Exit 77 (ctest: skipped)
# when the cluster cannot start here, saying why.
#
# Usage: slurm_test.sh CLI MAKEFILE_EVAL DEMO_MANIFEST TMP_DIR
set -u
# shellcheck source=batch_common.sh
source "$(dirname "$0")/batch_common.sh"
if [ $# -ne 4 ]; then
  echo "usage: $0 CLI MAKEFILE_EVAL DEMO_MANIFEST TMP_DIR" >&2
  exit 2
fi
CLI=$1 MAKEFILE_EVAL=$2 DEMO_MANIFEST=$3 TMP=$4
fail() {
  echo "slurm_test: FAIL: $*" >&2
  exit 1
}
skip() {
  echo "slurm_test: SKIPPED: $*" >&2
  exit 77
}
say() { echo "slurm_test: $*"; }

for b in munged slurmctld slurmd sbatch squeue scancel; do
  command -v "$b" > /dev/null || skip "$b not found (install munge and slurm-wlm)"
done
[ "$(id -u)" = 0 ] || skip "the test cluster runs its daemons as root"
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
DEMO=$(cd "$(dirname "$DEMO_MANIFEST")" && pwd)

rm -rf "$TMP"
mkdir -p "$TMP"/{munge,state,spool,log} || fail "$TMP: cannot create"
cd "$TMP" || fail "$TMP: cannot enter"
export SLURM_CONF=$TMP/slurm.conf

cleanup() {
  scancel --quiet --user=root 2> /dev/null
  for p in "$TMP/slurmd.pid" "$TMP/slurmctld.pid" "$TMP/munge/munged.pid"; do
    [ -f "$p" ] && kill "$(cat "$p")" 2> /dev/null
  done
  sleep 1
  for p in "$TMP/slurmd.pid" "$TMP/slurmctld.pid" "$TMP/munge/munged.pid"; do
    [ -f "$p" ] && kill -KILL "$(cat "$p")" 2> /dev/null
  done
}
trap cleanup EXIT

# ---------------------------------------------------------------- cluster
chmod 700 munge
head -c 1024 /dev/urandom > munge/munge.key && chmod 400 munge/munge.key
munged --key-file="$TMP/munge/munge.key" --socket="$TMP/munge/munge.sock" \
  --pid-file="$TMP/munge/munged.pid" --log-file="$TMP/munge/munged.log" \
  --seed-file="$TMP/munge/seed" -f > /dev/null 2>&1 || skip "munged does not start: $(tail -n 2 munge/munged.log)"
cat > slurm.conf << EOF
ClusterName=aetest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$TMP/munge/munge.sock
CredType=cred/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$TMP/state
SlurmdSpoolDir=$TMP/spool
SlurmctldPidFile=$TMP/slurmctld.pid
SlurmdPidFile=$TMP/slurmd.pid
SlurmctldLogFile=$TMP/log/slurmctld.log
SlurmdLogFile=$TMP/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=localhost CPUs=2 RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$TMP/slurm.conf" > /dev/null 2>&1 || skip "slurmctld does not start: $(tail -n 3 log/slurmctld.log)"
slurmd -f "$TMP/slurm.conf" > /dev/null 2>&1 || skip "slurmd does not start: $(tail -n 3 log/slurmd.log)"
up=0
for _ in $(seq 60); do
  sinfo -h -o %t 2> /dev/null | grep -q idle && { up=1; break; }
  sleep 0.5
done
[ $up = 1 ] || skip "the node does not come up: $(sinfo 2>&1 | tail -n 1); $(tail -n 3 log/slurmd.log)"
say "cluster up: $(sinfo -h -o '%P %D %t %N')"

# ---------------------------------------------------------------- inputs
write_reduced_manifest "$DEMO" manifest.json
MAKE_ARGS=(-f "$MAKEFILE_EVAL" "CLI=$CLI" "MANIFEST=$TMP/manifest.json" FRAMES=600:640
  DETECTOR=image SHARD=20 THREADS=1 "EXTRA=--bootstrap 100")
N_TASKS=4  # GT shards: 2 sequences x 2

# Waits until the queue is empty (at most $1 s).
wait_queue() {
  local end=$((SECONDS + $1))
  while [ -n "$(squeue -h 2> /dev/null)" ]; do
    [ $SECONDS -lt $end ] || fail "jobs still queued after $1 s: $(squeue -h | head -n 3)"
    sleep 1
  done
}

make "${MAKE_ARGS[@]}" EVAL=A -j2 > a.log 2>&1 || { tail -n 20 a.log >&2; fail "local make into A failed"; }
say "local run into A done"

# ---------------------------------------------------------------- (a)
t0=$SECONDS
make "${MAKE_ARGS[@]}" EVAL=S slurm > s.log 2>&1 || { cat s.log >&2; fail "(a) make slurm failed"; }
grep -q "$N_TASKS of $N_TASKS GT shards" s.log || fail "(a) expected all $N_TASKS tasks: $(cat s.log)"
wait_queue 600
[ -s S/comparison.md ] || fail "(a) no S/comparison.md (tables job log: $(tail -n 5 S/slurm/tables.log 2>&1))"
n=$(compare_outputs A S) || exit 1
[ "$n" -gt 40 ] || fail "(a) only $n files compared"
say "(a) ok in $((SECONDS - t0)) s: $n files identical to the local run"

# ---------------------------------------------------------------- (b)
t0=$SECONDS
make "${MAKE_ARGS[@]}" EVAL=C slurm > c1.log 2>&1 || { cat c1.log >&2; fail "(b) make slurm failed"; }
array=$(sed -n 's/^slurm: job array \([0-9]*\):.*/\1/p' c1.log)
[ -n "$array" ] || fail "(b) no job array in: $(cat c1.log)"
running=
for _ in $(seq 300); do
  running=$(squeue -h -t R -j "$array" -o %i 2> /dev/null | grep '_' | head -n 1)
  [ -n "$running" ] && break
  sleep 0.2
done
[ -n "$running" ] || fail "(b) no task of array $array ever ran"
scancel "$running"
say "(b) cancelled task $running while it ran"
wait_queue 600
[ ! -e C/comparison.md ] || fail "(b) tables were written although a task was cancelled"
# Which GT shards are incomplete now (one results.json missing is enough).
incomplete=0
for ((k = 0; k < N_TASKS; ++k)); do
  n=$("$CLI" score --items "C/slurm/task-$k.items.json" --skip-fresh --newer-than C/.settings \
    --count-stale)
  [ "$n" -gt 0 ] && incomplete=$((incomplete + 1))
done
make "${MAKE_ARGS[@]}" EVAL=C slurm > c2.log 2>&1 || { cat c2.log >&2; fail "(b) re-submission failed"; }
if [ $incomplete -gt 0 ]; then
  grep -q "$incomplete of $N_TASKS GT shards" c2.log ||
    fail "(b) re-submission should score $incomplete of $N_TASKS shards: $(cat c2.log)"
else
  grep -q "every shard is complete" c2.log || fail "(b) expected nothing to score: $(cat c2.log)"
  say "(b) the cancel came after the task had finished its items"
fi
wait_queue 600
[ -s C/comparison.md ] || fail "(b) no C/comparison.md after the re-submission"
n=$(compare_outputs A C) || exit 1
[ "$n" -gt 40 ] || fail "(b) only $n files compared"
say "(b) ok in $((SECONDS - t0)) s: $incomplete incomplete shard(s) re-submitted, $n files identical"
say "PASS"
