#!/usr/bin/env bash
# Submits a planned batch (Makefile.eval `slurm`) to Slurm: one job array
# with a task per GT shard that is not complete (each task runs
# `score --items EVAL/slurm/task-N.items.json --skip-fresh`: it renders its GT
# once and scores every model of that shard), then one job that depends on the
# array and runs Makefile.eval's `tables` (the exact merges and the tables).
# Tasks whose results are all fresh are not submitted, so re-submitting after
# a failure or a cancelled task reruns only what is missing.
#
# Called by Makefile.eval; the arguments are its variables:
#   slurm-submit.sh CLI SLURM_DIR TASKS SETTINGS "SCORE_FLAGS" "SBATCH_FLAGS" MAKE_CMD...
# Prints the job ids. Assumes EVAL, the cache and the inputs are on a file
# system every node sees at the same path, with atomic rename(2) there.
set -euo pipefail
if [ $# -lt 7 ]; then
  echo "usage: $0 CLI SLURM_DIR TASKS SETTINGS SCORE_FLAGS SBATCH_FLAGS MAKE_CMD..." >&2
  exit 2
fi
cli=$1 dir=$2 tasks=$3 settings=$4 score_flags=$5 sbatch_flags=$6
shift 6
command -v sbatch > /dev/null || { echo "slurm: sbatch not found (install slurm-wlm)" >&2; exit 2; }

stale=()
for ((k = 0; k < tasks; ++k)); do
  # shellcheck disable=SC2086
  n=$("$cli" score --items "$dir/task-$k.items.json" --skip-fresh --newer-than "$settings" \
    --count-stale $score_flags)
  [ "$n" -gt 0 ] && stale+=("$k")
done

# POSIX single quotes (the job scripts run under /bin/sh).
q() {
  local a
  for a; do printf "'%s' " "${a//\'/\'\\\'\'}"; done
}
q1() { printf "'%s'" "${1//\'/\'\\\'\'}"; }  # one word, no trailing space
merge_cmd=$(q "$@")
dep=""
if [ ${#stale[@]} -gt 0 ]; then
  list=$(IFS=,; echo "${stale[*]}")
  # shellcheck disable=SC2086
  array=$(sbatch --parsable --job-name=ae-score --array="$list" $sbatch_flags \
    --output="$dir/task-%a.log" \
    --wrap="$(q1 "$cli") score --items $(q1 "$dir")/task-\$SLURM_ARRAY_TASK_ID.items.json --skip-fresh --newer-than $(q1 "$settings") --batch-progress $(q1 "$dir/../batches") $score_flags")
  array=${array%%;*}
  dep="--dependency=afterok:$array --kill-on-invalid-dep=yes"
  echo "slurm: job array $array: ${#stale[@]} of $tasks GT shards to score (tasks $list)"
else
  echo "slurm: every shard is complete"
fi
# shellcheck disable=SC2086
merge=$(sbatch --parsable --job-name=ae-tables $dep $sbatch_flags --output="$dir/tables.log" \
  --wrap="$merge_cmd")
echo "slurm: job ${merge%%;*}: merges and tables after the array (log $dir/tables.log)"
