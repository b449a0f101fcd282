#!/usr/bin/env bash
# The paper's Fig. 9 and Sec. 3.5 as flocsim reproduces them: weak attraction (A_N 9; F 150,
# a 20, a_A 35) at the Fig. 3(a) fibers.
#   1. runs sweeps/fig9_gr.toml (A_N 0 and 9 at mu_stat 1 and 5, 2 seeds each) and
#      sweeps/fig9_attraction.toml (one bisection on mu_stat per A_N, 2 seeds a point), each run
#      to strain 1500 in a 2 L box; a stopped sweep resumes where it was,
#   2. plots g(r) per (A_N, mu_stat) (g_r.png, Fig. 9),
#   3. writes summary.json: every point, each A_N's mu_min bracket, then the claims.
# Runs go to runs/fig9_gr and runs/fig9_attraction (not in git). MU_MIN=skip leaves the
# bisections out (their claim is then undecided).
# Usage: bash gallery/fig9-attraction/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig9-attraction}
DIR=${DIR:-runs/fig9_gr}
DIR_MU=${DIR_MU:-runs/fig9_attraction}
[ -x "$FLOCSIM" ] || { echo "fig9-attraction: build flocsim first (README.md)" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/fig9_gr.toml -o "$DIR" --cores "${CORES:-2}"
if [ "${MU_MIN:-run}" != skip ]; then
  "$FLOCSIM" sweep run sweeps/fig9_attraction.toml -o "$DIR_MU" --cores "${CORES:-2}"
fi
echo "fig9-attraction: sweeps done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/fig9-attraction/plot_fig9.py "$DIR" --mu-min "$DIR_MU" --out "$OUT"
