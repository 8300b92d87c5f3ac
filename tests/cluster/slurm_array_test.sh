#!/usr/bin/env bash
# A real one-node Slurm cluster (Debian's slurm-wlm and munge, as root): slurmctld and slurmd on
# localhost with a slurm.conf and a munge key made here, in a temporary folder. Submits
# tools/cluster/gapf-array.sbatch over a batch of 4 rendered sequences with 2 array tasks and checks
#   - every sequence has its outputs, byte-identical (--no-timings) to a single-process run;
#   - a task cancelled mid-run (scancel) and resubmitted alone resumes: the sequence it finished
#     is not redone, the one it was cut in is, and the tree equals the single-process run.
# Exit 77 (ctest: skipped) with a message where the cluster cannot start (not root, no Slurm,
# slurmctld or slurmd does not come up). Daemons are stopped on every exit.
#   usage: slurm_array_test.sh GAPF GAPF_RENDER SOURCE_DIR
set -uo pipefail

GAPF=$1 RENDER=$2 SRC=$3
MODEL=$SRC/models/gapf-yolov8n-320.onnx
MISSION=$SRC/data/sample/mission.json
SCRIPT=$SRC/tools/cluster/gapf-array.sbatch
TIMEOUT_S=${GAPF_SLURM_TIMEOUT_S:-400}

skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; for f in "$T"/log/*.log "$T"/jobs/*.log; do [[ -f $f ]] && { echo "--- $f"; tail -n 20 "$f"; }; done; exit 1; }

[[ $(id -u) -eq 0 ]] || skip "the one-node Slurm cluster needs root (slurmd runs jobs as any user)"
for c in slurmctld slurmd munged mungekey sbatch squeue scontrol scancel python3; do
  command -v "$c" >/dev/null || skip "$c is not installed (tools/setup/install-deps.sh --tests installs slurm-wlm and munge)"
done

T=$(mktemp -d /tmp/gapf-slurm.XXXXXX)
chmod 755 "$T"
mkdir -p "$T"/{log,state,spool,jobs,munge-key,munge-run}
chmod 700 "$T/munge-key"
export SLURM_CONF=$T/slurm.conf

cleanup() {
  scontrol shutdown >/dev/null 2>&1
  for p in slurmd.pid slurmctld.pid munge-run/munged.pid; do
    [[ -s $T/$p ]] && kill "$(cat "$T/$p")" 2>/dev/null
  done
  sleep 1
  for p in slurmd.pid slurmctld.pid munge-run/munged.pid; do
    [[ -s $T/$p ]] && kill -9 "$(cat "$T/$p")" 2>/dev/null
  done
  rm -rf "$T"
}
trap cleanup EXIT

# munge: our own key, socket and daemon.
mungekey -c -k "$T/munge-key/munge.key" -b 1024 >/dev/null 2>&1 || skip "mungekey could not make a key"
chmod 600 "$T/munge-key/munge.key"
munged -f --socket="$T/munge-run/munge.socket" --key-file="$T/munge-key/munge.key" --log-file="$T/log/munged.log" \
  --pid-file="$T/munge-run/munged.pid" --seed-file="$T/munge-run/munged.seed" || skip "munged does not start: $(tail -n 3 "$T/log/munged.log")"

# Two free TCP ports for slurmctld and slurmd.
read -r CTLD_PORT SLURMD_PORT < <(python3 -c 'import socket
s=[socket.socket() for _ in range(2)]
[x.bind(("127.0.0.1",0)) for x in s]
print(*[x.getsockname()[1] for x in s])')
HOST=$(hostname -s)
cat > "$SLURM_CONF" <<CONF
ClusterName=gapftest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
AuthType=auth/munge
AuthInfo=socket=$T/munge-run/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=3600
KillWait=5
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=2 RealMemory=1000 State=UNKNOWN
PartitionName=gapf Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -i -f "$SLURM_CONF" >"$T/log/slurmctld.out" 2>&1 || skip "slurmctld cannot start: $(tail -n 3 "$T/log/slurmctld.out" "$T/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" >"$T/log/slurmd.out" 2>&1 || skip "slurmd cannot start: $(tail -n 3 "$T/log/slurmd.out" "$T/log/slurmd.log" 2>/dev/null)"
for ((i = 0; i < 60; i++)); do
  state=$(sinfo -h -N -o %t 2>/dev/null | head -n 1)
  [[ $state == idle ]] && break
  sleep 1
done
[[ $state == idle ]] || skip "the one-node cluster did not come up in 60 s (node state '${state:-none}'): $(tail -n 3 "$T/log/slurmctld.log" "$T/log/slurmd.log")"
echo "cluster up: $HOST, slurmctld port $CTLD_PORT, slurmd port $SLURMD_PORT"

# The batch: 4 short flights over the sample's world (so its mission fits), at 4 altitudes.
# seq-c, the second of array task 1, is the longest: the task is cancelled while on it.
B=$T/batch
frames=(8 8 60 8)
alts=(26 30 34 38)
for k in 0 1 2 3; do
  name=seq-$(printf "\\x$(printf %x $((97 + k)))")
  "$RENDER" --log-level error sequence --out "$B/$name" --frames "${frames[$k]}" --altitude "${alts[$k]}" --width 320 --height 180 \
    --supersample 1 --seed 3 || fail "gapf-render $name"
done
ARGS=(--input "$B" --model "$MODEL" --mission "$MISSION" --no-timings --allow-unobserved)  # the sample mission is not under these rendered flights

t0=$EPOCHREALTIME
"$GAPF" run "${ARGS[@]}" --out "$T/single" --quiet >"$T/jobs/single.log" 2>&1 || fail "single-process run"
single_s=$(awk "BEGIN {print $EPOCHREALTIME - $t0}")

# Waits until job $1 has left the queue (bounded).
wait_job() {
  local deadline=$((SECONDS + TIMEOUT_S))
  while [[ -n $(squeue -h -j "$1" -o %i 2>/dev/null) ]]; do
    ((SECONDS < deadline)) || fail "job $1 still queued or running after ${TIMEOUT_S} s"
    sleep 0.5
  done
}
task_state() { scontrol show job "$1_$2" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -n 1 | cut -d= -f2; }
submit() {  # extra sbatch options..., then -- gapf run options
  local opts=()
  while [[ $1 != -- ]]; do opts+=("$1"); shift; done
  shift
  sbatch --parsable --chdir="$T" --output="$T/jobs/gapf-%A_%a.log" --export=ALL,GAPF_BIN="$GAPF" "${opts[@]}" "$SCRIPT" "$@"
}

# 1. The array over the batch equals the single-process run.
t0=$EPOCHREALTIME
job=$(submit --array=1-2 -- "${ARGS[@]}" --out "$T/slurm" --quiet) || fail "sbatch"
wait_job "$job"
slurm_s=$(awk "BEGIN {print $EPOCHREALTIME - $t0}")
for t in 1 2; do [[ $(task_state "$job" $t) == COMPLETED ]] || fail "array task $t: $(task_state "$job" $t)"; done
for s in seq-a seq-b seq-c seq-d; do
  for f in path.json obstacles.json map.bt map.bt.classes; do [[ -s $T/slurm/$s/$f ]] || fail "$s/$f missing"; done
done
diff -r "$T/single" "$T/slurm" >/dev/null || fail "the array's outputs differ from the single-process run: $(diff -rq "$T/single" "$T/slurm")"
grep -q -- "--shard 1/2" "$T/jobs/gapf-${job}_1.log" && grep -q -- "--shard 2/2" "$T/jobs/gapf-${job}_2.log" || fail "tasks did not take shards 1/2 and 2/2"
echo "array of 2 tasks: byte-identical to the single-process run"
printf 'wall time: single process %.1f s, Slurm array (submit to done, 2 tasks) %.1f s\n' "$single_s" "$slurm_s"

# 2. Task 1 cancelled mid-run (after seq-a, during seq-c), then resubmitted alone.
job=$(submit --array=1-2 -- "${ARGS[@]}" --out "$T/cut") || fail "sbatch"
deadline=$((SECONDS + TIMEOUT_S))
until [[ -s $T/cut/seq-a/path.json ]]; do
  ((SECONDS < deadline)) || fail "seq-a was not finished in ${TIMEOUT_S} s"
  sleep 0.1
done
scancel "${job}_1"
wait_job "$job"
[[ $(task_state "$job" 1) == CANCELLED ]] || fail "task 1 is $(task_state "$job" 1), not CANCELLED"
[[ $(task_state "$job" 2) == COMPLETED ]] || fail "task 2 is $(task_state "$job" 2)"
[[ -e $T/cut/seq-c/path.json ]] && fail "seq-c was complete before the cancel: the cut was not mid-run"
a_before=$(stat -c %Y.%N "$T/cut/seq-a/path.json")
again=$(submit --array=1 --export=ALL,GAPF_BIN="$GAPF",GAPF_SHARDS=2 -- "${ARGS[@]}" --out "$T/cut") || fail "sbatch (resubmit)"
wait_job "$again"
[[ $(task_state "$again" 1) == COMPLETED ]] || fail "the resubmitted task is $(task_state "$again" 1)"
grep -q "seq-a.*complete (skipped)" "$T/jobs/gapf-${again}_1.log" || fail "the resubmitted task did not skip the finished seq-a"
[[ $(stat -c %Y.%N "$T/cut/seq-a/path.json") == "$a_before" ]] || fail "seq-a was rewritten"
[[ -z $(find "$T/cut" -name '.*.tmp.*') ]] || fail "temporary files left: $(find "$T/cut" -name '.*.tmp.*')"
diff -r "$T/single" "$T/cut" >/dev/null || fail "after the resubmit the outputs differ from the single-process run: $(diff -rq "$T/single" "$T/cut")"
echo "task cancelled mid-run and resubmitted: seq-a kept, seq-c redone, tree byte-identical to the single-process run"

# 3. The script refuses to run outside an array.
env -u SLURM_ARRAY_TASK_ID bash "$SCRIPT" --input "$B" >/dev/null 2>&1
[[ $? -eq 2 ]] || fail "gapf-array.sbatch outside an array should exit 2"
echo "PASSED"
