#!/usr/bin/env bash
# Cost per step against N_fib at fixed nL^3 (issue: "cost per step linear in N_fib for
# homogeneous suspensions"): the Fig. 3(b) and 3(c) suspensions (nL^3 = 20, both homogeneous)
# in boxes of 1.587, 2, 2.52, 3.175 and 4 L, i.e. 80, 160, 320, 640 and 1280 fibers, each placed
# and sheared to STRAIN (default 2) by bench/run_case on one thread. Prints one table row per
# case: steps per second, microseconds per fiber-step, and peak resident memory. Take it on an
# otherwise idle machine.
#   bash bench/scaling.sh [RUN_CASE] [STRAIN]
set -euo pipefail
cd "$(dirname "$0")/.."
run_case=${1:-./build/bench/run_case}
strain=${2:-2}
[ -x "$run_case" ] || { echo "scaling.sh: build bench/run_case first" >&2; exit 2; }
echo "| scene | N_fib | box (L) | steps/s | us per fiber-step | peak memory (MiB) |"
echo "|---|---|---|---|---|---|"
for scene in fig3c fig3b; do
  for pair in 80:1.5874 160:2 320:2.5198 640:3.1748 1280:4; do
    n=${pair%%:*} box=${pair#*:}
    out=$("$run_case" "scenes/$scene.toml" --strain "$strain" --set suspension.box="$box" --threads 1)
    fibers=$(sed -n 's/^run_case [^:]*: \([0-9]*\) fibers.*/\1/p' <<<"$out")
    [ "$fibers" = "$n" ] || { echo "scaling.sh: $scene in a $box L box has $fibers fibers, not $n" >&2; exit 1; }
    steps=$(sed -n 's/.* \([0-9.e+]*\) steps\/s,.*/\1/p' <<<"$out")
    memory=$(sed -n 's/^  peak memory *\([0-9.]*\) MiB.*/\1/p' <<<"$out")
    awk -v s="$scene" -v n="$n" -v b="$box" -v r="$steps" -v m="$memory" \
      'BEGIN { printf "| %s | %d | %s | %.0f | %.2f | %s |\n", s, n, b, r, 1e6 / (r * n), m }'
  done
done
