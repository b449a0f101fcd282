#!/usr/bin/env bash
# The paper's Fig. 7 as flocsim reproduces it: homogeneity against fiber curvature b/R_U and
# concentration (N_seg 5), and <n_c>_ss against b/R_U at nL^3 = 20 for N_seg 5 and 3.
#   1. runs sweeps/fig7_curvature.toml (6 curvatures x 3 concentrations x 2 seeds) and
#      sweeps/fig7_segments.toml (N_seg 3, 6 curvatures x 2 seeds), each to strain 1500 in a 2 L
#      box; a stopped sweep resumes where it was,
#   2. plots the map (curvature_map.png, Fig. 7a) and the <n_c>_ss curves (n_c.png, Fig. 7b),
#   3. writes summary.json: every point with its verdict, g(0.01L), <n_c> and wall time, then the
#      claims beside the paper's statements.
# Runs go to runs/fig7_curvature and runs/fig7_segments (not in git).
# Usage: bash gallery/fig7-curvature/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig7-curvature}
DIR=${DIR:-runs/fig7_curvature}
DIR3=${DIR3:-runs/fig7_segments}
[ -x "$FLOCSIM" ] || { echo "fig7-curvature: build flocsim first (README.md)" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/fig7_curvature.toml -o "$DIR" --cores "${CORES:-2}"
"$FLOCSIM" sweep run sweeps/fig7_segments.toml -o "$DIR3" --cores "${CORES:-2}"
echo "fig7-curvature: sweeps done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/fig7-curvature/plot_fig7.py "$DIR" --segments "$DIR3" --out "$OUT"
