#!/usr/bin/env bash
# The paper's Fig. 6 as flocsim reproduces it: the threshold concentration against 1/S_eff.
#   1. runs sweeps/fig6_stiffness.toml (one bisection on nL^3 per stiffness, 1/S_eff 10-1000, two
#      seeds a point, each run to strain 1500 in a 2 L box; a stopped sweep resumes where it was),
#   2. plots (nL^3)_thr with each bisection's bracket and the crowding factor (threshold.png),
#   3. writes summary.json: every bracket and its points, the wall time, then the claims beside
#      the paper's statements.
# Runs go to runs/fig6_stiffness (not in git). Usage: bash gallery/fig6-stiffness/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig6-stiffness}
DIR=${DIR:-runs/fig6_stiffness}
[ -x "$FLOCSIM" ] || { echo "fig6-stiffness: build flocsim first (README.md)" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/fig6_stiffness.toml -o "$DIR" --cores "${CORES:-2}"
echo "fig6-stiffness: sweep done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/fig6-stiffness/plot_fig6.py "$DIR" --out "$OUT"
