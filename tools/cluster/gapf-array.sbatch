#!/bin/bash
# Slurm array job: one `gapf run` per array task over one batch, each task taking its shard.
#
#   sbatch --array=1-N tools/cluster/gapf-array.sbatch --input BATCH --out OUT --model MODEL [gapf run options]
#
# Task k of the array (SLURM_ARRAY_TASK_ID = k, 1-based) runs `gapf run ... --shard k/N`: sequence
# i of the batch (in name order) belongs to task (i mod N) + 1. N is GAPF_SHARDS when set, else
# the array's highest task id, so rerunning some tasks of an N-task array needs GAPF_SHARDS=N:
#
#   sbatch --array=3,7 --export=ALL,GAPF_SHARDS=8 tools/cluster/gapf-array.sbatch ...
#
# Every task writes only OUT/<its sequences>/ (atomically, path.json last), so all tasks share one
# output tree on a shared file system with no coordination. A requeued or resubmitted task skips
# the sequences whose path.json exists and redoes the one that was cut (tools/cluster/README.md).
# GAPF_BIN: the gapf executable (default: gapf on PATH).
#SBATCH --job-name=gapf-run
#SBATCH --cpus-per-task=1
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=gapf-%A_%a.log
set -euo pipefail

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  echo "gapf-array.sbatch: not an array task (submit with sbatch --array=1-N)" >&2
  exit 2
fi
shards="${GAPF_SHARDS:-${SLURM_ARRAY_TASK_MAX:-}}"
task="${SLURM_ARRAY_TASK_ID}"
if ! [[ "$shards" =~ ^[1-9][0-9]*$ && "$task" =~ ^[1-9][0-9]*$ ]] || (( task > shards )); then
  echo "gapf-array.sbatch: array task $task of $shards shards: use --array=1-N (1-based) and GAPF_SHARDS=N when rerunning some" >&2
  exit 2
fi
echo "gapf-array.sbatch: job ${SLURM_ARRAY_JOB_ID:-?} task $task -> --shard $task/$shards on $(hostname) (restart ${SLURM_RESTART_COUNT:-0})"
exec "${GAPF_BIN:-gapf}" run "$@" --shard "$task/$shards"
