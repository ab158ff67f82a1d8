#!/usr/bin/env bash
# `make slurm-check`: a one-node Slurm cluster from Debian's slurm-wlm and munge (daemons
# started directly, no systemd), the example job array and merge job, and three checks:
# the merged file equals a single run byte for byte; a shard killed mid-run and
# resubmitted resumes from its checkpoints; a failed shard cancels the merge. The daemons
# this script started are stopped by their pid files on exit.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/target/release/stickslip"
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
w=$(mktemp -d)
node=$(hostname -s)
stop() {
  for d in slurmd slurmctld munged; do
    [ -f "$w/$d.pid" ] && kill "$(cat "$w/$d.pid")" 2>/dev/null || true
  done
  sleep 1
  rm -rf "$w"
}
trap stop EXIT
mkdir -p "$w/state" "$w/spool" "$w/work"
mungekey -c -f -k "$w/munge.key" >/dev/null 2>&1 || dd if=/dev/urandom of="$w/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$w/munge.key"
munged --force --key-file="$w/munge.key" --socket="$w/munge.socket" --pid-file="$w/munged.pid" \
  --log-file="$w/munged.log" --seed-file="$w/munge.seed"
cpus=$(nproc)
# The scheduler starts a job as soon as it can (no batching delay, a pass every second
# rather than every minute): the checks' jobs take a second each, and with Slurm's
# defaults each waited about 3 s for a pass, a third of this check's time.
cat > "$w/slurm.conf" <<CONF
ClusterName=stickslip-ci
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$w/munge.socket
StateSaveLocation=$w/state
SlurmdSpoolDir=$w/spool
SlurmctldPidFile=$w/slurmctld.pid
SlurmdPidFile=$w/slurmd.pid
SlurmctldLogFile=$w/slurmctld.log
SlurmdLogFile=$w/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0,sched_interval=1,sched_min_interval=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
DependencyParameters=kill_invalid_depend
ReturnToService=2
MpiDefault=none
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$w/slurm.conf"
slurmctld -i
slurmd
for _ in $(seq 1 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
  sleep 0.5
done
sinfo -h -o "%N %T %c" | grep -qE 'idle' || { cat "$w"/*.log; echo "FAIL: the node did not come up"; exit 1; }
echo "slurm: one-node cluster up ($(sinfo -h -o '%N %T %c cpus'))"

state() { scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' '; }
wait_for() { # job ids...: until none is pending or running
  for _ in $(seq 1 600); do
    [ -z "$(squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  echo "FAIL: jobs $* did not finish"; squeue; exit 1
}

cd "$w/work"
mkdir -p experiments
cp "$root/.ci/small.json" experiments/m.json
key=$("$bin" key experiments/m.json)
export STICKSLIP="$bin"

# 1. Array of 3 shards, then the merge after them; compare with a single run.
start=$(date +%s.%N)
jid=$(sbatch --parsable --array=1-3 --cpus-per-task=1 "$root/examples/slurm/fig3-array.sh" experiments/m.json)
mid=$(sbatch --parsable --dependency=afterok:"$jid" "$root/examples/slurm/fig3-merge.sh" experiments/m.json)
wait_for "$jid" "$mid"
case "$(state "$mid")" in *COMPLETED*) ;; *) cat slurm-* ; echo "FAIL: merge job $(state "$mid")"; exit 1;; esac
"$bin" run experiments/m.json --results single 2>/dev/null >/dev/null
cmp "results/$key.mcap" "single/$key.mcap" || { echo "FAIL: the merged file differs from a single run"; exit 1; }
printf 'slurm: 3 array tasks + merge: merged file equals a single run byte for byte (%.1f s)\n' \
  "$(echo "$(date +%s.%N) - $start" | bc)"
[ -f reports/ci-small/report.md ] || { echo "FAIL: the merge job wrote no report"; exit 1; }
# The merge job recomputed a sample of each shard (merge --verify), and each agreed.
for k in 1 2 3; do
  grep -q '"value": "agrees"' "results/$key.shard-$k-of-3.verify.json" \
    || { echo "FAIL: shard $k of 3 was not verified before the merge"; exit 1; }
done

# 2. A shard killed mid-run and resubmitted resumes.
python3 - "$root/.ci/small.json" experiments/big.json <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["name"] = "ci-big"; m["grid"]["v_star"]["n"] = 60; m["grid"]["gamma"]["n"] = 60
m["integration"]["t_end"] = 300; m["integration"]["t_transient"] = 150
json.dump(m, open(sys.argv[2], "w"))
PY
bkey=$("$bin" key experiments/big.json)
jid=$(sbatch --parsable --array=1-2 --cpus-per-task=1 "$root/examples/slurm/fig3-array.sh" experiments/big.json)
for _ in $(seq 1 600); do
  n=$(ls "results/$bkey.shard-1-of-2.partial" 2>/dev/null | grep -c '^block-.*\.json$' || true)
  [ "$n" -ge 1 ] && break
  sleep 0.05
done
scancel --signal=KILL "${jid}_1"
wait_for "$jid"
[ ! -e "results/$bkey.shard-1-of-2.mcap" ] || { echo "FAIL: shard 1 finished before it was killed"; exit 1; }
# Resubmit the same range: the finished shard is reused, the killed one resumes.
rid=$(sbatch --parsable --array=1-2 --cpus-per-task=2 "$root/examples/slurm/fig3-array.sh" experiments/big.json)
mid=$(sbatch --parsable --dependency=afterok:"$rid" "$root/examples/slurm/fig3-merge.sh" experiments/big.json)
wait_for "$rid" "$mid"
grep -h "resumed" slurm-"${rid}"_1.out || { cat slurm-"${rid}"_1.out; echo "FAIL: the resubmitted shard did not resume"; exit 1; }
grep -q "no integration" slurm-"${rid}"_2.out || { cat slurm-"${rid}"_2.out; echo "FAIL: the finished shard was integrated again"; exit 1; }
"$bin" run experiments/big.json --results single 2>/dev/null >/dev/null
cmp "results/$bkey.mcap" "single/$bkey.mcap" || { echo "FAIL: merged after resume differs"; exit 1; }
echo "slurm: killed shard resubmitted, resumed, merged to the single-run bytes"

# 3. A kind's manifest (a tiny onset map: 6 basin values) as a job array of 3 shards of
# its parts, merged (each shard's parts verified, one each), equals a single run.
cp "$root/.ci/small-onset.json" experiments/onset.json
okey=$("$bin" key experiments/onset.json)
jid=$(sbatch --parsable --array=1-3 --cpus-per-task=1 "$root/examples/slurm/fig3-array.sh" experiments/onset.json)
mid=$(VERIFY=1 sbatch --parsable --export=ALL --dependency=afterok:"$jid" "$root/examples/slurm/fig3-merge.sh" experiments/onset.json)
wait_for "$jid" "$mid"
case "$(state "$mid")" in *COMPLETED*) ;; *) cat slurm-* ; echo "FAIL: onset merge job $(state "$mid")"; exit 1;; esac
"$bin" run experiments/onset.json --results single 2>/dev/null >/dev/null
cmp "results/$okey.mcap" "single/$okey.mcap" || { echo "FAIL: the merged onset map differs from a single run"; exit 1; }
for k in 1 2 3; do
  grep -q '"value": "agrees"' "results/$okey.shard-$k-of-3.verify.json" \
    || { echo "FAIL: onset shard $k of 3 was not verified before the merge"; exit 1; }
done
[ -f reports/ci-onset/onset.csv ] || { echo "FAIL: the onset merge job wrote no report"; exit 1; }
echo "slurm: an onset map as 3 array tasks of parts + merge: the bytes of a single run"

# 4. A failed shard cancels the merge instead of leaving it pending.
echo '{ "name": "broken" }' > experiments/bad.json
jid=$(sbatch --parsable --array=1-2 "$root/examples/slurm/fig3-array.sh" experiments/bad.json)
mid=$(sbatch --parsable --dependency=afterok:"$jid" "$root/examples/slurm/fig3-merge.sh" experiments/bad.json)
wait_for "$jid" "$mid"
case "$(state "$mid")" in *CANCELLED*) ;; *) echo "FAIL: merge after a failed shard is $(state "$mid")"; exit 1;; esac
echo "slurm: a failed shard cancelled the merge ($(state "$mid"))"
echo "slurm-check: all checks passed"
