#!/bin/sh
# tools/cluster/slice.sbatch -- one Slurm array task = one slice of a split
# render (tools/cluster/slice.sh).  Submitted by slurm.sh, which exports:
#   FARM_TOOLS  this folder (sbatch runs a copy of this script elsewhere)
#   FARM_N FARM_ITER FARM_DIR FARM_SCENE   slices, iterations, shared folder, scene
#   FARM_OPTS   mcpm options (split on spaces), MCPM the binary
# By hand:  sbatch --array=0-$((N-1)) --export=ALL,FARM_TOOLS=...,... slice.sbatch
#SBATCH --job-name=mcpm-slice
#SBATCH --output=mcpm-slice-%A_%a.out
#SBATCH --requeue
# shellcheck disable=SC2086 # FARM_OPTS is a list of options
exec sh "$FARM_TOOLS/slice.sh" "$SLURM_ARRAY_TASK_ID" "$FARM_N" "$FARM_ITER" "$FARM_DIR" \
    "$FARM_SCENE" $FARM_OPTS
