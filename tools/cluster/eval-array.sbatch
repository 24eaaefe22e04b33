#!/bin/sh
# `eval relations` (or `hunt`) as a Slurm job array: each task scores its shard of the
# scenes into OUT/shard_<task>.json; merge them with a job that waits for the array:
#   job=$(sbatch --parsable --array=0-7 tools/cluster/eval-array.sbatch OUT --mix broad --scenes 3000)
#   sbatch --dependency=afterok:$job --wrap "scenecheck merge OUT/shard_*.json --json OUT/relations.json"
# For the hunt: SCENECHECK_COMMAND=hunt and its options (--scenes N --out DIR ...).
#SBATCH --job-name=scenecheck-eval
#SBATCH --cpus-per-task=2
#SBATCH --output=scenecheck-eval-%A_%a.out
set -eu
: "${SCENECHECK:=scenecheck}"
: "${SCENECHECK_COMMAND:=eval relations}"
out=$1
shift
mkdir -p "$out"
# No --shard: the command takes it from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT.
# shellcheck disable=SC2086
exec "$SCENECHECK" $SCENECHECK_COMMAND "$@" --jobs "${SLURM_CPUS_PER_TASK:-2}" \
  --json "$out/shard_${SLURM_ARRAY_TASK_ID}.json"
