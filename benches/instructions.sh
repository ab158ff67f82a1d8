#!/usr/bin/env bash
# `make bench-ir`: the instructions the map's batch kernel executes, counted by callgrind, on
# each SIMD path valgrind runs (avx2 and baseline; it has no AVX-512) and for both methods,
# against the counts in benches/instructions.txt for the same compiler.
#
# Timings on a shared machine swing by tens of percent within minutes; an instruction count
# does not move at all between runs of the same binary. So this is how a change to the
# kernel's code, or to code the optimiser inlines into it, is seen to make it larger or
# smaller: a change of 0.5% is a change, which no timing here can show. It counts
# instructions, not time: fewer instructions that wait longer on each other can be slower.
#
# The run is Fig. 3's plane on a 24 x 24 grid with its t_end, one thread, nothing recorded but
# one point, `--toggle-collect` on the batch kernel (everything it calls included).
#   BENCH_IR_UPDATE=1   write the counts as the new baseline for this compiler
#   BENCH_IR_TOLERANCE  the largest growth that passes, in percent (default 1)
# Exit status 1 when a count grew by more than the tolerance.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${BIN:-target/release/stickslip}"
baseline=benches/instructions.txt
tolerance="${BENCH_IR_TOLERANCE:-1}"
if ! command -v valgrind > /dev/null; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq valgrind > /dev/null
fi
rustc=$(rustc --version | cut -d' ' -f2)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
touch "$baseline"
printf '%-9s %-10s %16s %16s %8s\n' path method instructions baseline change
status=0
for method in rk4 rk4-event; do
  python3 - "$method" > "$tmp/m.json" <<'EOF'
import json, sys
m = json.load(open("experiments/fig3.json"))
m["name"] = "bench-ir"
m["grid"]["v_star"]["n"] = m["grid"]["gamma"]["n"] = 24
m["integration"]["method"] = sys.argv[1]
m["record"] = {"stride": [0, 0], "points": [[1, 1]], "edge_points": 0, "decimate": 20}
json.dump(m, sys.stdout)
EOF
  for path in avx2 baseline; do
    out="$tmp/$path-$method.out"
    STICKSLIP_SIMD=$path RAYON_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
      --toggle-collect='stickslip::classify::batch_kernel' \
      "$bin" run "$tmp/m.json" --results "$tmp/results" --force > /dev/null 2> "$tmp/err" ||
      { cat "$tmp/err"; exit 1; }
    count=$(awk '/^summary:/ { print $2 }' "$out")
    [ -n "$count" ] && [ "$count" -gt 0 ] || { echo "bench-ir: no count for $path $method"; exit 1; }
    key="$rustc $path $method"
    old=$(awk -v k="$key" '$1 " " $2 " " $3 == k { print $4 }' "$baseline")
    change="-"
    if [ -n "$old" ]; then
      change=$(awk -v a="$count" -v b="$old" 'BEGIN { printf "%+.2f%%", (a - b) * 100 / b }')
      if awk -v a="$count" -v b="$old" -v t="$tolerance" 'BEGIN { exit !((a - b) * 100 / b > t) }'; then
        status=1
      fi
    fi
    printf '%-9s %-10s %16s %16s %8s\n' "$path" "$method" "$count" "${old:--}" "$change"
    if [ -n "${BENCH_IR_UPDATE:-}" ]; then
      grep -v "^$key " "$baseline" > "$tmp/b" || true
      echo "$key $count" >> "$tmp/b"
      sort "$tmp/b" > "$baseline"
    fi
  done
done
[ -n "${BENCH_IR_UPDATE:-}" ] && echo "bench-ir: wrote the counts for rustc $rustc to $baseline"
[ "$status" -eq 0 ] || echo "bench-ir: a count grew by more than $tolerance% against $baseline (rustc $rustc)"
exit $status
