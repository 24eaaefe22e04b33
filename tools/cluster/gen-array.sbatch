#!/bin/sh
# One synthetic dataset written by a Slurm job array: every task writes its shard (its
# BOP scenes) into the same folder, which ends up exactly as one process would write it.
#   sbatch --array=0-15 tools/cluster/gen-array.sbatch GENERATOR FRAMES OUT [GEN OPTIONS]
#   e.g. sbatch --array=0-15 tools/cluster/gen-array.sbatch random:kind=broad 100000 /shared/broad
#SBATCH --job-name=scenecheck-gen
#SBATCH --cpus-per-task=2
#SBATCH --output=scenecheck-gen-%A_%a.out
set -eu
: "${SCENECHECK:=scenecheck}"
generator=$1 frames=$2 out=$3
shift 3
# No --shard: gen takes it from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT.
exec "$SCENECHECK" gen "$generator" --frames "$frames" --out "$out" "$@"
