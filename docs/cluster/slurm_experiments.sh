#!/usr/bin/env bash
# Amble's experiments over a whole CommonRoad collection on a Slurm cluster:
# one job-array task per shard (`cargo xtask experiments --shard I/N`), then
# one job that merges the shards (`cargo xtask report`). Slurm schedules;
# Amble only splits the list and merges the results. See docs/cluster/README.md.
#
# Submit from the workspace root, on a login node:
#
#   docs/cluster/slurm_experiments.sh submit /data/commonroad /scratch/$USER/amble 200
#
# (folder of .xml files, output folder, number of shards). That builds the
# task runner once, submits the array (tasks 1..N) and the merge job, which
# starts when every task has ended. Slurm then runs this same script once per
# array task, in `shard` mode, and once in `merge` mode.
#
#SBATCH --job-name=amble-experiments
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --output=amble-%x-%A_%a.log
set -euo pipefail

mode=${1:?usage: $0 submit SCENARIO_DIR OUT_DIR SHARDS | shard | merge}
# the task runner, built once in release (array tasks must not all build it)
xtask=${AMBLE_XTASK:-$PWD/target/release/xtask}

case "$mode" in
submit)
    scenarios=$(realpath "${2:?scenario folder}")
    out=$(realpath -m "${3:?output folder}")
    shards=${4:?number of shards}
    mkdir -p "$out"
    cargo build --release -p xtask
    export AMBLE_SCENARIOS="$scenarios" AMBLE_OUT="$out" AMBLE_SHARDS="$shards" AMBLE_XTASK="$xtask"
    array=$(sbatch --parsable --export=ALL --array="1-$shards" "$0" shard)
    # afterany: the merge runs even if a task failed, and then names the
    # shard whose summary.json is missing (resubmit it with --array=I)
    sbatch --export=ALL --dependency="afterany:$array" --job-name=amble-report \
        --output="$out/report.log" "$0" merge
    echo "submitted array $array ($shards shards) and its merge; results in $out"
    ;;
shard)
    # one slice of the sorted list: file k (from 0) is in shard k mod N + 1;
    # one run at a time (--jobs 1) keeps the timing figures single-threaded
    i=${SLURM_ARRAY_TASK_ID:?run by sbatch --array}
    "$xtask" experiments \
        --scenarios "${AMBLE_SCENARIOS:?}" \
        --methods baseline,proposed \
        --shard "$i/${AMBLE_SHARDS:?}" \
        --jobs 1 --no-figures \
        --out "${AMBLE_OUT:?}/shard-$i"
    ;;
merge)
    # one summary.json, report.md and per-file outcome table for the whole list
    "$xtask" report "${AMBLE_OUT:?}"/shard-* \
        --no-figures \
        --out "$AMBLE_OUT/merged" \
        --table "$AMBLE_OUT/merged/CORPUS.md"
    ;;
*)
    echo "unknown mode $mode: submit | shard | merge" >&2
    exit 2
    ;;
esac
