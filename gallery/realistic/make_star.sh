#!/usr/bin/env bash
# The star test floc beyond the paper's Fig. 5: mu_crit(S_eff) from S_eff = 0.01 to 10, on one
# plot with the paper's range (issue "do real wood fibers flocculate by friction alone?").
#   1. runs sweeps/star_stiff.toml (S_eff 1-10, brackets of 0.01; a stopped sweep resumes where
#      it was) beside the paper's range of runs/fig5_star (S_eff 0.01-3, brackets of 0.2), which
#      gallery/fig5-star/make.sh makes,
#   2. draws the star at strain 0, 50 and 100 at the two ends of the S_eff = 4 bracket,
#   3. plots both sweeps together (the narrower bracket where they share an S_eff) and writes
#      gallery/realistic/star/{mu_crit.png,star_sheet.png,summary.json} with the claims.
# Runs go to runs/fig5_star and runs/star_stiff (not in git).
#   bash gallery/realistic/make_star.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/realistic/star}
[ -x "$FLOCSIM" ] || { echo "realistic/star: build flocsim first (README.md)" >&2; exit 2; }
mkdir -p "$OUT"

[ -f runs/fig5_star/search.json ] || { echo "realistic/star: run gallery/fig5-star/make.sh first" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/star_stiff.toml -o runs/star_stiff --cores "${CORES:-2}"
echo "realistic/star: sweep done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"

frames=$(mktemp -d)
trap 'rm -rf "$frames"' EXIT
bash gallery/fig5-star/draw_bracket.sh "$FLOCSIM" runs/star_stiff 4 "$frames"
/usr/bin/python3 gallery/fig5-star/plot_star.py runs/fig5_star runs/star_stiff --frames "$frames" \
  --out "$OUT" --paper-max 1 --title "Star test floc, strain 100: S_eff 0.01 to 10"
