#!/usr/bin/env bash
# Merge step of montecarlo/cluster/slurm-array.sbatch: one campaign file from the N shard files,
# identical to a single-process run. Refuses (exit 2, writing nothing) when a shard is missing or
# incomplete, comes from another campaign or another navmc build.
#
#   sbatch --dependency=afterok:$jid montecarlo/cluster/slurm-merge.sbatch PREFIX N
#SBATCH --job-name=navmc-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=navmc-merge-%j.log
set -euo pipefail
prefix=$1 n=$2
shards=()
for ((k = 1; k <= n; k++)); do shards+=("$prefix.shard-$k-of-$n.h5"); done
navmc merge -o "$prefix.h5" "${shards[@]}" --quiet
