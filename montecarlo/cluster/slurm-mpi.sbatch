#!/usr/bin/env bash
# Slurm + MPI: one navmc campaign over every node of the allocation, one rank per node with one
# TBB thread per allocated core, one output file (no merge step):
#
#   sbatch --nodes=4 montecarlo/cluster/slurm-mpi.sbatch campaign.toml /scratch/me/out.h5
#
# Needs a navmc built with NAVMC_MPI against the cluster's MPI (Open MPI here), the same build on
# every node (rank 0 refuses ranks of another build or other input files), and the campaign's
# files on a shared file system. A job that is pre-empted or times out resumes where it stopped
# when it is requeued: rank 0 closes the file as "interrupted" and the next run continues it.
#SBATCH --job-name=navmc-mpi
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --output=navmc-mpi-%j.log
set -euo pipefail
campaign=$1 out=$2
resume=()
[[ -e "$out" ]] && resume=(--resume)
# Open MPI's mpirun takes the allocation from Slurm; PE= gives each rank its task's cores (the
# default binds a rank to one core, and its threads would share it). --progress: the ranks have no
# terminal, and the log should show runs done, runs/s and the ETA.
rc=0
mpirun -n "$SLURM_NTASKS" --map-by "ppr:1:node:PE=$SLURM_CPUS_PER_TASK" \
  navmc run "$campaign" -o "$out" --threads "$SLURM_CPUS_PER_TASK" --progress "${resume[@]}" || rc=$?
# 3: complete, some runs diverged or failed (a result, recorded in the file).
[[ $rc -eq 0 || $rc -eq 3 ]]
