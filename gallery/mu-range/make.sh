#!/usr/bin/env bash
# The paper's Sec. 3.2 as flocsim reproduces it: the Fig. 3(a) fibers (5, 75, 20, 0.05, 0.8, 0.7)
# against the static friction coefficient.
#   1. runs sweeps/mu_range.toml (mu_stat 0, 1, 2, 5, 10, 20, 40, 3 seeds each) and
#      sweeps/mu_min.toml (a bisection on mu_stat, 2 seeds a point), each run to strain 1500 in a
#      2 L box; a stopped sweep resumes where it was,
#   2. plots g(0.01L), g over 0.02-0.2 L and <n_c> against mu_stat (mu_range.png),
#   3. writes summary.json: every point, mu_min's bracket, then the claims beside the paper's.
# Runs go to runs/mu_range and runs/mu_min (not in git). MU_MIN=skip leaves the bisection out
# (its claim is then undecided).
# Usage: bash gallery/mu-range/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/mu-range}
DIR=${DIR:-runs/mu_range}
DIR_MU=${DIR_MU:-runs/mu_min}
[ -x "$FLOCSIM" ] || { echo "mu-range: build flocsim first (README.md)" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/mu_range.toml -o "$DIR" --cores "${CORES:-2}"
if [ "${MU_MIN:-run}" != skip ]; then
  "$FLOCSIM" sweep run sweeps/mu_min.toml -o "$DIR_MU" --cores "${CORES:-2}"
fi
echo "mu-range: sweeps done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/mu-range/plot_mu_range.py "$DIR" --mu-min "$DIR_MU" --out "$OUT"
