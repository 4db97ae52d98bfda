#!/usr/bin/env bash
# Queues the sweep on a Slurm cluster: an array of N shard jobs, then a merge job that
# starts only when all of them succeeded (--dependency=afterok).
#   scripts/slurm/submit.sh N SHARD_DIR OUT_DIR [reproduce options...]
# e.g. scripts/slurm/submit.sh 8 /scratch/alsm-shards results --reps 3
# ALSM_SIM names the binary (default: target/release/alsm-sim, built if missing); it must
# be reachable from every node. Prints the two job ids. SBATCH_ARGS go to both sbatch calls.
set -euo pipefail
[ $# -ge 3 ] || { sed -n 2,8p "$0"; exit 2; }
n=$1 shards=$2 merged=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
sim=${ALSM_SIM:-$here/../../target/release/alsm-sim}
if [ ! -x "$sim" ]; then
    cargo build --release -p alsm-sim --manifest-path "$here/../../Cargo.toml"
fi
sim=$(cd "$(dirname "$sim")" && pwd)/$(basename "$sim")
mkdir -p "$shards"
export ALSM_SIM=$sim ALSM_OUT=$shards ALSM_MERGED=$merged
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array=0-$((n - 1)) --export=ALL \
    "$here/reproduce.sbatch" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency=afterok:"$array" --export=ALL \
    "$here/merge.sbatch")
echo "shards: job $array (array 0-$((n - 1))), merge: job ${merge%%;*}"
