#!/bin/sh
# tools/cluster/merge.sbatch -- the merge after every slice of the array
# finished (slurm.sh submits it with --dependency=afterok:ARRAY).  Exports
# as slice.sbatch, plus FARM_OUT (the image; FARM_OUT.stats beside it),
# FARM_MERGE_OPTS (e.g. --variance V) and MERGE (the binary).
#SBATCH --job-name=mcpm-merge
#SBATCH --output=mcpm-merge-%j.out
set -eu
set --
k=0
while [ "$k" -lt "$FARM_N" ]; do
    set -- "$@" "$FARM_DIR/slice-$k.ckpt"
    k=$((k + 1))
done
# shellcheck disable=SC2086 # FARM_MERGE_OPTS is a list of options
exec "$MERGE" -o "$FARM_OUT" --stats "$FARM_OUT.stats" ${FARM_MERGE_OPTS:-} "$@"
