#!/usr/bin/env bash
# The paper's Figs. 10-12 as flocsim reproduces them: short fibers (r_p 35, mu_stat 20), rigid,
# flexible straight and U-shaped, with and without weak attraction, nL^3 17-52.4.
#   1. runs sweeps/fig10_12_short.toml (18 points x 2 seeds, each to strain 50 in a 1.5 L box; a
#      stopped sweep resumes where it was),
#   2. plots g(r) at nL^3 52.4 beside the Fig. 3(a) floc (g_r.png, Fig. 10), eta_sp (eta_sp.png,
#      Fig. 11) and <pp>_xz (pp_xz.png, Fig. 12) against nL^3,
#   3. writes summary.json: every point with its errors and wall time, then the claims.
# Runs go to runs/fig10_12_short (not in git). Usage: bash gallery/fig10-12-short-fibers/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig10-12-short-fibers}
DIR=${DIR:-runs/fig10_12_short}
[ -x "$FLOCSIM" ] || { echo "fig10-12-short-fibers: build flocsim first (README.md)" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/fig10_12_short.toml -o "$DIR" --cores "${CORES:-2}"
echo "fig10-12-short-fibers: sweep done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/fig10-12-short-fibers/plot_short.py "$DIR" --floc gallery/fig3/fig3a.json --out "$OUT"
