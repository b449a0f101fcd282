#!/usr/bin/env bash
# Floc strength, after Schmid et al. (2000) as the paper's Sec. 3.1 tells it: a floc extracted
# from the box into shear disperses slowly, much faster if S_eff or mu_stat is lower.
#   1. extracts the 93-fiber floc of the saved Fig. 3(a) state (tests/data/fig3a_floc_state.h5,
#      strain 150; it spans the 2 L box, so it comes out cut open) with 2 L of free space around
#      it, into runs/floc_strength/floc.txt,
#   2. runs sweeps/floc_strength.toml (S_eff 0.05 and 4 x mu_stat 0.5 and 20, strain 20; a
#      stopped sweep resumes where it was),
#   3. plots the largest floc against strain and writes gallery/realistic/floc_strength/
#      {floc_strength.png,summary.json} with the claims.
#   bash gallery/realistic/make_floc_strength.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/realistic/floc_strength}
DIR=${DIR:-runs/floc_strength}
[ -x "$FLOCSIM" ] || { echo "realistic/floc_strength: build flocsim first (README.md)" >&2; exit 2; }
mkdir -p "$OUT" "$DIR"
if [ ! -f "$DIR/floc.txt" ]; then
  "$FLOCSIM" extract tests/data/fig3a_floc_state.h5 --margin 2 -o "$DIR/floc.txt"
fi
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/floc_strength.toml -o "$DIR" --cores "${CORES:-2}"
echo "realistic/floc_strength: sweep done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/realistic/plot_floc_strength.py "$DIR" --out "$OUT"
