#!/bin/bash
# A SLURM job array running one spring sweep over several nodes.
#
# Each array task runs the I-th of N interleaved slices of the grid (`--shard I/N`, I from 0)
# into its own directory; a task that is cancelled or times out can be resubmitted with the
# same command and resumes where it stopped (finished points are in its sweep.csv). When all
# tasks are done, join the shards (this refuses shards of different grids or configurations):
#
#     spinejump sweep merge out/sweep/shard-* --out out/sweep/merged
#
# The merged directory is a whole-grid sweep: running the same `spinejump sweep` command
# with `--out out/sweep/merged` (and no --shard) solves any point a shard did not finish and
# redraws the contour maps. Submit with `sbatch docs/slurm-sweep.sh`; edit the grid, the
# configuration and the resources below. N (SHARDS) must equal the array size.
#
#SBATCH --job-name=spinejump-sweep
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=out/sweep/slurm-%A_%a.log

set -euo pipefail
SHARDS=8
I=${SLURM_ARRAY_TASK_ID:?run this as a SLURM array job}

spinejump sweep \
  --k 50:240:20 --lrest 0.6:1.0:21 \
  --config configs/sample.toml --model hybrid \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "${I}/${SHARDS}" \
  --out "out/sweep/shard-${I}"
