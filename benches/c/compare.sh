#!/usr/bin/env bash
# `make bench-c`: Fig. 3 by a plain C + OpenMP baseline and by `stickslip run --force`,
# alternately, ROUNDS times each (default 3), on every core; prints each wall time, the
# medians and their ratio. MODE=paper (the default) times benches/c/fig3_paper.c against
# experiments/fig3.json, MODE=event benches/c/fig3_event.c against experiments/fig3-event.json.
# STICKSLIP_SIMD picks the kernel's path.
set -euo pipefail
cd "$(dirname "$0")/../.."
rounds="${ROUNDS:-3}"
bin=target/release/stickslip
mode="${MODE:-paper}"
case "$mode" in
  paper) manifest=experiments/fig3.json ;;
  event) manifest=experiments/fig3-event.json ;;
  *) echo "MODE must be paper or event, not $mode" >&2; exit 2 ;;
esac
c="target/fig3_$mode"
gcc -O2 -fopenmp -ffp-contract=off -o "$c" "benches/c/fig3_$mode.c" -lm
results=$(mktemp -d)
trap 'rm -rf "$results"' EXIT
now() { date +%s.%N; }
cs=() ; ss=()
for _ in $(seq "$rounds"); do
  t=$(now); out=$("$c"); tc=$(awk -v a="$(now)" -v b="$t" 'BEGIN { printf "%.2f", a - b }')
  t=$(now); "$bin" run --force --results "$results" "$manifest" > /dev/null 2>&1; ts=$(awk -v a="$(now)" -v b="$t" 'BEGIN { printf "%.2f", a - b }')
  echo "$mode: C: ${tc} s ($out); stickslip (${STICKSLIP_SIMD:-best path}): ${ts} s"
  cs+=("$tc"); ss+=("$ts")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {if (NR % 2) print a[(NR+1)/2]; else printf "%.2f\n", (a[NR/2] + a[NR/2+1]) / 2}'; }
mc=$(median "${cs[@]}"); ms=$(median "${ss[@]}")
echo "median: C ${mc} s, stickslip ${ms} s, stickslip $(awk -v a="$mc" -v b="$ms" 'BEGIN { printf "%.1f", a / b }')x faster"
