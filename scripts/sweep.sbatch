#!/usr/bin/env bash
# A kiln sweep on a Slurm cluster: one array task per point, two cores each.
#
#   kiln sweep sweeps/mu.toml --out runs/mu --prepare             # once: the shared settled bed
#   sbatch --array=0-4 scripts/sweep.sbatch sweeps/mu.toml runs/mu
#   kiln sweep --collect runs/mu                                  # when all tasks are done
#
# One point of the paper's scene (12,505 particles) runs 1 to 2 h per
# 20 s of drum time on two cores of the project's machine and needs under
# 200 MB of memory (its DEM process holds about 25 MB); the limits below leave room for slower nodes. A task
# that is killed or times out resumes from its checkpoint when it is
# submitted again, and a finished point is skipped.
#SBATCH --job-name=kiln-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=03:00:00
#SBATCH --output=kiln-sweep-%A_%a.log
set -euo pipefail
sweep=${1:?usage: sbatch --array=0-N scripts/sweep.sbatch SWEEP.toml OUT}
out=${2:?usage: sbatch --array=0-N scripts/sweep.sbatch SWEEP.toml OUT}
kiln=${KILN:-kiln}
"$kiln" sweep "$sweep" --out "$out" --jobs 1 --quiet \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}"
