#!/usr/bin/env bash
# Slurm job array: one shard of a navmc campaign per array task. Submit with the merge step as a
# dependent job (montecarlo/cluster/README.md):
#
#   jid=$(sbatch --parsable --array=1-16 montecarlo/cluster/slurm-array.sbatch campaign.toml out)
#   sbatch --dependency=afterok:$jid montecarlo/cluster/slurm-merge.sbatch out 16
#
# Every task must run the same navmc build (merge refuses shards of different builds): install
# one build on a shared file system, or build with -DNAVMC_NATIVE=OFF for heterogeneous nodes.
# A task that is pre-empted or times out resumes where it stopped when it is requeued.
#SBATCH --job-name=navmc-shard
#SBATCH --cpus-per-task=8
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --output=navmc-shard-%A_%a.log
set -euo pipefail
campaign=$1 prefix=$2
k=$SLURM_ARRAY_TASK_ID
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array: sbatch --array=1-N}
shard="$prefix.shard-$k-of-$n.h5"
resume=()
[[ -e "$shard" ]] && resume=(--resume)
# Slurm sends SIGTERM before a time-out or pre-emption: navmc closes the shard file as
# "interrupted" (exit 143) and the requeued task continues it.
rc=0
srun navmc run "$campaign" -o "$shard" --shard "$k/$n" --threads "$SLURM_CPUS_PER_TASK" --quiet "${resume[@]}" || rc=$?
# 3: complete, some runs diverged or failed (a result, recorded in the file).
[[ $rc -eq 0 || $rc -eq 3 ]]
