#!/bin/bash
# actuate-cli batch on a Slurm cluster: one array task per job of the batch, then one dependent
# job that writes the summary (docs/batch.md, "On a cluster").
#
# Submit it as a plain script (not through sbatch): it counts the jobs, submits itself as the
# array and the collect job after it, and prints both job ids:
#
#   OUT=/scratch/study BATCH_ARGS="--sweep detection.audio.sigma=2,2.5,3" \
#     packaging/slurm/actuate-batch.sbatch /data/sessions/*/
#
#   OUT          the batch's output folder (on a file system every node sees)   required
#   BATCH_ARGS   further batch options (--model, --params, --sweep ...)          optional
#   ACTUATE_CLI  the executable (default: actuate-cli on PATH)                    optional
#   SBATCH_ARGS  options for both submissions (--partition, --account ...)        optional
#   MAX_PARALLEL array tasks at a time (the %N of --array)                        optional
#
# Each array task runs `actuate-cli batch INPUTS --out OUT BATCH_ARGS` with Slurm's
# SLURM_ARRAY_TASK_ID in its environment, which makes batch run job N of the list only (the
# order of `batch ... --list`); the collect job runs `batch --collect OUT` once every task ended
# (afterany: a failed task leaves its result out of the summary, not the summary undone).
# Resubmitting the same command redoes only the jobs without an up-to-date result.
#SBATCH --job-name=actuate-batch
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=actuate-batch-%A_%a.log
set -euo pipefail

cli=${ACTUATE_CLI:-actuate-cli}
: "${OUT:?set OUT to the batch output folder}"
read -r -a batch_args <<< "${BATCH_ARGS:-}"
read -r -a sbatch_args <<< "${SBATCH_ARGS:-}"

if [[ -n "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  # An array task: batch reads SLURM_ARRAY_TASK_ID and runs that one job.
  inputs=()
  while IFS= read -r line; do inputs+=("$line"); done < "$OUT/.slurm-inputs"
  exec "$cli" batch "${inputs[@]}" --out "$OUT" "${batch_args[@]}" --quiet
fi

if [[ $# -eq 0 ]]; then
  echo "usage: OUT=DIR [BATCH_ARGS=...] $0 SESSION|PROJECT..." >&2
  exit 2
fi
mkdir -p "$OUT"
# The inputs travel in a file: the array tasks read the same list in the same order.
printf '%s\n' "$@" > "$OUT/.slurm-inputs"
count=$("$cli" batch "$@" --out "$OUT" "${batch_args[@]}" --list | wc -l)
if [[ "$count" -eq 0 ]]; then
  echo "no jobs" >&2
  exit 1
fi
limit=${MAX_PARALLEL:+%$MAX_PARALLEL}
script=$(readlink -f "$0")
# Exported rather than listed in --export, whose commas would split a --sweep's values.
export OUT BATCH_ARGS="${BATCH_ARGS:-}" ACTUATE_CLI="$cli"
array=$(sbatch --parsable "${sbatch_args[@]}" --array="0-$((count - 1))$limit" --export=ALL \
  "$script")
array=${array%%;*}
collect=$(sbatch --parsable "${sbatch_args[@]}" --dependency="afterany:$array" \
  --job-name=actuate-collect --output="actuate-collect-%j.log" \
  --wrap="$(printf '%q ' "$cli" batch --collect "$OUT" --no-snapshot)")
echo "array job $array ($count tasks), collect job $collect: summary in $OUT/summary.csv"
