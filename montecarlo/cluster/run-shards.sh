#!/usr/bin/env bash
# Run one campaign as N shards in parallel on this machine, then merge them into one file that is
# identical to a single-process run (montecarlo/SCHEMA.md, "Shard files and merged files").
#
#   montecarlo/cluster/run-shards.sh CAMPAIGN.toml OUT.h5 [N] [THREADS_PER_SHARD]
#
# Each shard is an ordinary campaign file (OUT.h5.shard-K-of-N.h5) that `navmc run --shard K/N
# --resume` continues after an interruption; re-running this script resumes the shards that are
# not complete. The shard files are kept (delete them once OUT.h5 is checked). NAVMC names the
# navmc program (default: navmc on PATH).
set -euo pipefail
if [[ $# -lt 2 ]]; then
  sed -n '2,11p' "$0" >&2
  exit 2
fi
campaign=$1 out=$2 n=${3:-2} threads=${4:-1}
navmc=${NAVMC:-navmc}
pids=()
shards=()
for ((k = 1; k <= n; k++)); do
  shard="$out.shard-$k-of-$n.h5"
  shards+=("$shard")
  resume=()
  [[ -e "$shard" ]] && resume=(--resume)
  "$navmc" run "$campaign" -o "$shard" --shard "$k/$n" --threads "$threads" --quiet "${resume[@]}" \
    > "$shard.log" 2>&1 &
  pids+=($!)
done
failed=0
for ((k = 0; k < n; k++)); do
  # Exit code 3 (complete, some runs diverged or failed) is a result, not an error.
  rc=0
  wait "${pids[$k]}" || rc=$?
  if [[ $rc -ne 0 && $rc -ne 3 ]]; then
    echo "shard $((k + 1))/$n failed (exit $rc), see ${shards[$k]}.log; run this script again to resume it" >&2
    failed=1
  fi
done
[[ $failed -eq 0 ]] || exit 1
"$navmc" merge -o "$out" "${shards[@]}" --quiet
