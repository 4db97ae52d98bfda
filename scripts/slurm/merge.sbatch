#!/usr/bin/env bash
# The job that runs after every shard of reproduce.sbatch succeeded: merges
# $ALSM_OUT/shard-* into $ALSM_MERGED, the files an unsharded sweep writes.
#SBATCH --job-name=alsm-merge
#SBATCH --output=alsm-merge-%j.log
set -euo pipefail
: "${ALSM_SIM:?}" "${ALSM_OUT:?}" "${ALSM_MERGED:?}"
exec "$ALSM_SIM" merge --out "$ALSM_MERGED" "$ALSM_OUT"/shard-*
