#!/bin/sh
# The `slurm` test: a one-node Slurm on localhost (tools/cluster/local-slurm.sh) runs a
# 4-task job array of `gen` and of `eval relations`; the array's dataset must equal one
# process's file for file, byte for byte, and the merged eval shards its --json.
#   tests/slurm_check.sh SCENECHECK SOURCE_DIR WORK_DIR
set -eu
[ $# -eq 3 ] || { echo "usage: $0 SCENECHECK SOURCE_DIR WORK_DIR" >&2; exit 2; }
bin=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cleanup() { "$src/tools/cluster/local-slurm.sh" stop "$work/slurm"; }
trap cleanup EXIT
eval "$("$src/tools/cluster/local-slurm.sh" start "$work/slurm")"
export SLURM_CONF

gen="random:kind=broad --frames 24 --scene-frames 3"
rel="--scenes 8 --frames 4 --settle-frames 2"

# One process each.
"$bin" gen $gen --out "$work/gen_one" >/dev/null
"$bin" eval relations $rel --jobs 1 --json "$work/relations_one.json" >/dev/null || [ $? -eq 1 ]

# The same as 4-task arrays (two tasks at a time on the two CPUs).
export SCENECHECK="$bin"
# shellcheck disable=SC2086
sbatch --wait --quiet --array=0-3 --cpus-per-task=1 --output="$work/gen_%a.out" \
  "$src/tools/cluster/gen-array.sbatch" ${gen%% *} 24 "$work/gen_array" --scene-frames 3
# eval relations exits 1 when a goal is missed: the report is still whole.
cat > "$work/eval.sh" <<JOB
#!/bin/sh
"$bin" eval relations $rel --jobs 1 --json "$work/relations_\$SLURM_ARRAY_TASK_ID.json" \
  >"$work/eval_\$SLURM_ARRAY_TASK_ID.out" || [ \$? -eq 1 ]
JOB
chmod +x "$work/eval.sh"
sbatch --wait --quiet --array=0-3 --cpus-per-task=1 --output=/dev/null "$work/eval.sh"

for t in 0 1 2 3; do
  grep -q "gen: shard $t/4 from the Slurm job array" "$work/gen_$t.out" ||
    { echo "slurm_check: gen task $t did not take its shard:"; cat "$work/gen_$t.out"; exit 1; }
  grep -q "eval relations: shard $t/4 from the Slurm job array" "$work/eval_$t.out" ||
    { echo "slurm_check: eval task $t did not take its shard"; exit 1; }
done
diff -r "$work/gen_one" "$work/gen_array" >/dev/null ||
  { echo "slurm_check: the array's dataset differs from one process's"; diff -rq "$work/gen_one" "$work/gen_array" | head; exit 1; }
"$bin" merge "$work"/relations_[0-3].json --json "$work/relations_merged.json"
cmp "$work/relations_one.json" "$work/relations_merged.json" ||
  { echo "slurm_check: the merged eval differs from one process's"; exit 1; }
echo "slurm_check: a 4-task array of gen and of eval relations equals one process, byte for byte"
