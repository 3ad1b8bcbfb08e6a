#!/usr/bin/env bash
# Wall time and runs/s of one campaign on this machine three ways, alternated within each
# repetition so that machine noise hits every variant alike; prints each repetition, then the
# median of each variant and its ratio to the first (bench/README.md, "Threads, MPI ranks and
# shards"):
#   threads   navmc run C -o a.h5 --threads 2                      (1 process x 2 threads)
#   mpi       mpirun -n 2 navmc run C -o b.h5 --threads 1          (2 ranks x 1 thread)
#   shards    2 shards x 1 thread in parallel, then navmc merge    (montecarlo/cluster/run-shards.sh)
#
#   bench/cluster_scaling.sh [CAMPAIGN.toml] [REPETITIONS] [SCRATCH_DIR]
#
# NAVMC names the navmc program (default build/app/navmc), MPIRUN the launcher (default mpirun).
# The files are overwritten at each repetition and removed at the end.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
campaign=${1:-$here/montecarlo/campaigns/ci-consistency.toml}
reps=${2:-3}
dir=${3:-$(mktemp -d)}
navmc=${NAVMC:-$here/build/app/navmc}
mpirun=${MPIRUN:-mpirun}
mpi_flags=(-n 2 --oversubscribe)
[[ $(id -u) -eq 0 ]] && mpi_flags+=(--allow-run-as-root)
mkdir -p "$dir"

now() { date +%s.%N; }
elapsed() { echo "$2 - $1" | bc -l; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

runs=$("$navmc" run "$campaign" -o "$dir/probe.h5" --runs 1 --force -q | sed -n 's/.* runs of \([0-9]*\) complete.*/\1/p')
cells=$runs  # --runs 1: one run per cell
runs=$(awk -F= '/^runs *=/ {gsub(/ /, "", $2); print $2; exit}' "$campaign")
total=$((cells * runs))
echo "campaign $campaign: $cells cells x $runs runs = $total runs; $reps repetitions"
echo "rep  threads(s)  mpi(s)  shards(s)  merge(s)"
t_a=() t_b=() t_c=() t_m=()
for ((i = 1; i <= reps; i++)); do
  s=$(now); "$navmc" run "$campaign" -o "$dir/a.h5" --threads 2 --force -q > /dev/null; e=$(now)
  t_a+=("$(elapsed "$s" "$e")")
  s=$(now); "$mpirun" "${mpi_flags[@]}" "$navmc" run "$campaign" -o "$dir/b.h5" --threads 1 --force -q > /dev/null; e=$(now)
  t_b+=("$(elapsed "$s" "$e")")
  rm -f "$dir"/c.h5*
  s=$(now)
  "$navmc" run "$campaign" -o "$dir/c.h5.s1" --shard 1/2 --threads 1 -q > /dev/null &
  p1=$!
  "$navmc" run "$campaign" -o "$dir/c.h5.s2" --shard 2/2 --threads 1 -q > /dev/null &
  p2=$!
  wait $p1 $p2
  m=$(now)
  "$navmc" merge -o "$dir/c.h5" "$dir/c.h5.s1" "$dir/c.h5.s2" -q > /dev/null
  e=$(now)
  t_c+=("$(elapsed "$s" "$m")")
  t_m+=("$(elapsed "$m" "$e")")
  printf '%3d  %10.2f  %6.2f  %9.2f  %8.2f\n' "$i" "${t_a[-1]}" "${t_b[-1]}" "${t_c[-1]}" "${t_m[-1]}"
done
ma=$(median "${t_a[@]}") mb=$(median "${t_b[@]}") mc=$(median "${t_c[@]}") mm=$(median "${t_m[@]}")
printf 'median  1 process x 2 threads : %6.2f s  %6.1f runs/s\n' "$ma" "$(echo "$total / $ma" | bc -l)"
printf 'median  2 ranks x 1 thread    : %6.2f s  %6.1f runs/s  (%.2fx the threads time)\n' "$mb" \
  "$(echo "$total / $mb" | bc -l)" "$(echo "$mb / $ma" | bc -l)"
printf 'median  2 shards x 1 thread   : %6.2f s  %6.1f runs/s  (%.2fx), merge %.2f s, shards + merge %.2fx\n' \
  "$mc" "$(echo "$total / $mc" | bc -l)" "$(echo "$mc / $ma" | bc -l)" "$mm" "$(echo "($mc + $mm) / $ma" | bc -l)"
rm -f "$dir"/a.h5 "$dir"/b.h5 "$dir"/c.h5* "$dir"/probe.h5
