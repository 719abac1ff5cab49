#!/usr/bin/env bash
# A Slurm array job: task i fits line i of LIST (one sequence folder per line), exactly as one job
# of scripts/batch.sh, so that `scripts/batch.sh --summary OUT` lists the failures. A failed fit
# fails only its own task. Submit from the repository root, then list once every task has ended:
#
#   n=$(wc -l < LIST)
#   job=$(sbatch --parsable --array=1-"$n" scripts/batch.slurm LIST OUT [FIT_OPTIONS...])
#   sbatch --dependency=afterany:"$job" --wrap "scripts/batch.sh --summary OUT"
#
# BODIES names the program (default: bodies on PATH); each task gets the CPUs it asked for.
#SBATCH --job-name=bodies-fit
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
[[ $# -ge 2 && -n "${SLURM_ARRAY_TASK_ID:-}" ]] || {
  echo "usage: sbatch --array=1-N scripts/batch.slurm LIST OUT [FIT_OPTIONS...]" >&2
  exit 2
}
list=$1 out=$2
shift 2
seq=$(sed -n "${SLURM_ARRAY_TASK_ID}p" "$list")
[[ -n "$seq" ]] || { echo "batch.slurm: no line $SLURM_ARRAY_TASK_ID in $list" >&2; exit 2; }
mkdir -p "$out/logs" "$out/status"
"${SLURM_SUBMIT_DIR:-.}"/scripts/batch.sh --fit-one "${BODIES:-bodies}" "$out" "$seq" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
status=$(cat "$out/status/$(basename "$seq")")
exit "$status"
