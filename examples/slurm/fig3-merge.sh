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
# The merge checks each shard's CRCs, key and config; --verify also recomputes 459 points of
# each (of a map; of another kind, 459 parts, which is all of them), so that a node that
# computed other bits is caught before its shard is used (the merge then writes nothing).
# VERIFY=N recomputes N instead: for an onset map, whose parts take a minute each, VERIFY=1
# or 2. Each shard's check is in results/<key>.shard-K-of-N.verify.json.
"$bin" merge --verify${VERIFY:+=$VERIFY} "$manifest"
"$bin" report "$manifest"
