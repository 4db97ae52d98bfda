#!/usr/bin/env bash
# One shard of the sweep, as one task of a Slurm array: task I of an array of N runs
# `alsm-sim reproduce --shard I/N` into $ALSM_OUT/shard-I. Submit it with submit.sh, which
# also queues the merge. Every task must be given the same arguments (they name the sweep;
# merge refuses shards of different sweeps).
#SBATCH --job-name=alsm-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=alsm-shard-%A_%a.log
set -euo pipefail
: "${ALSM_SIM:?the alsm-sim binary to run}" "${ALSM_OUT:?the directory of the shards}"
: "${SLURM_ARRAY_TASK_ID:?run as an array job (sbatch --array=0-N)}"
exec "$ALSM_SIM" reproduce --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$ALSM_OUT/shard-$SLURM_ARRAY_TASK_ID" "$@"
