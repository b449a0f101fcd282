#!/usr/bin/env bash
# The paper's Fig. 5 as flocsim reproduces it: the critical static friction of the star test
# floc against S_eff.
#   1. runs sweeps/fig5_star.toml (one bisection on mu_stat per S_eff, each run the star sheared
#      to strain 100; a stopped sweep resumes where it was),
#   2. plots mu_crit(S_eff) with each bisection's bracket (mu_crit.png),
#   3. draws the star at strain 0, 50 and 100 for one intact and one dispersed run (the two ends
#      of the S_eff = 0.1 bracket; star_sheet.png),
#   4. writes summary.json: the brackets, every run's verdict and spread, the wall time, and the
#      claims list beside the paper's statements.
# Runs go to runs/fig5_star (not in git). Usage: bash gallery/fig5-star/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig5-star}
DIR=${DIR:-runs/fig5_star}
[ -x "$FLOCSIM" ] || { echo "fig5-star: build flocsim first (README.md)" >&2; exit 2; }
mkdir -p "$OUT"

start=$(date +%s)
"$FLOCSIM" sweep run sweeps/fig5_star.toml -o "$DIR" --cores "${CORES:-2}"
echo "fig5-star: sweep done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"

# The pictures: the runs at the two ends of the S_eff = 0.1 bracket.
frames=$(mktemp -d)
trap 'rm -rf "$frames"' EXIT
bash gallery/fig5-star/draw_bracket.sh "$FLOCSIM" "$DIR" 0.1 "$frames"
/usr/bin/python3 gallery/fig5-star/plot_star.py "$DIR" --frames "$frames" --out "$OUT"
