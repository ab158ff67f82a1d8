#!/bin/bash
# Merge the shards of a manifest into results/<key>.mcap (the bytes of a single run) and
# write its report. Submit with --dependency=afterok:<array job id>; a failed shard then
# cancels this job (Slurm's DependencyParameters=kill_invalid_depend) instead of leaving it
# pending.
#SBATCH --job-name=stickslip-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%j-merge.out
set -euo pipefail
manifest=${1:-experiments/fig3.json}
bin=${STICKSLIP:-target/release/stickslip}
# Each shard's CRCs, key and config are checked by the merge; a sample of its points is
# recomputed here, so that a node that computed other bits is caught before its shard is used.
key=$("$bin" key "$manifest")
for shard in results/"$key".shard-*-of-*.mcap; do
  "$bin" verify "$shard"
done
"$bin" merge "$manifest"
"$bin" report "$manifest"
