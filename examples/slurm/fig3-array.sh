#!/bin/bash
# One shard of a stickslip map per task of a Slurm job array. `stickslip run` takes the
# shard from SLURM_ARRAY_TASK_ID/_MIN/_MAX/_COUNT (a plain range such as --array=1-16)
# and its thread count from SLURM_CPUS_PER_TASK. Submit from the checkout:
#
#   jid=$(sbatch --parsable examples/slurm/fig3-array.sh experiments/fig3.json)
#   sbatch --dependency=afterok:$jid examples/slurm/fig3-merge.sh experiments/fig3.json
#
# A task that is killed or preempted resumes from its checkpoints when the same range is
# resubmitted; the shards that finished are reused (verified) without integrating. Do not
# resubmit one task as --array=K: Slurm then reports an array of one task, which is the
# whole grid as shard 1/1. To rerun one task alone, run `stickslip run MANIFEST --shard K/N`
# (an explicit --shard overrides the Slurm variables).
#SBATCH --job-name=stickslip-shard
#SBATCH --array=1-16
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
manifest=${1:-experiments/fig3.json}
exec "${STICKSLIP:-target/release/stickslip}" run "$manifest"
