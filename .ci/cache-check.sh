#!/usr/bin/env bash
# Proves the cache on a small manifest with the release binary: a run, a rerun that
# integrates nothing (by its log line), and a run killed with SIGKILL and resumed,
# compared byte for byte with the uninterrupted one. Then an outside reader checks the file.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/target/release/stickslip"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/a" "$work/b"
cp "$root/.ci/small.json" "$work/a/m.json"
cp "$root/.ci/small.json" "$work/b/m.json"

cd "$work/a"
key=$("$bin" key m.json)
"$bin" run m.json 2> run1.log
grep -q "integrated 900 points" run1.log || { cat run1.log; echo "FAIL: first run did not integrate"; exit 1; }
"$bin" run m.json 2> run2.log
grep -q "no integration" run2.log || { cat run2.log; echo "FAIL: rerun integrated"; exit 1; }
if grep -q "integrated" run2.log; then echo "FAIL: rerun integrated"; exit 1; fi
echo "cache: rerun used results/$key.mcap without integrating"

cd "$work/b"
RAYON_NUM_THREADS=1 "$bin" run m.json 2> /dev/null &
pid=$!
for _ in $(seq 1 5000); do
  n=$(ls "results/$key.partial" 2>/dev/null | grep -c '^block-.*\.json$' || true)
  [ "$n" -ge 1 ] && break
  sleep 0.002
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[ ! -e "results/$key.mcap" ] || { echo "FAIL: the run finished before it was killed"; exit 1; }
"$bin" run m.json 2> resume.log
grep -q "resumed" resume.log || { cat resume.log; echo "FAIL: no resumption"; exit 1; }
cmp "results/$key.mcap" "$work/a/results/$key.mcap" || { echo "FAIL: resumed file differs"; exit 1; }
echo "cache: killed run resumed ($(grep -o 'resumed [0-9]* of [0-9]*' resume.log)) to the same bytes"

python3 "$root/.ci/check_mcap.py" "$work/a/results/$key.mcap"
