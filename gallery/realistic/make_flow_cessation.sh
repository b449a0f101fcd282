#!/usr/bin/env bash
# Flow cessation, after Schmid et al. (2000) as the paper's Sec. 3.1 tells it: flocs formed in
# shear become trapped in elastically strained configurations when the shear stops.
#   1. copies the saved Fig. 3(a) state (tests/data/fig3a_floc_state.h5, strain 150) to
#      runs/flow_cessation/sheared.h5, the file the scene starts from,
#   2. runs sweeps/flow_cessation.toml (S_eff 0.05 and 4 x mu_stat 0, 0.5 and 20, time 10 after
#      the shear stops; a stopped sweep resumes where it was),
#   3. runs the fibers' own case (S_eff 0.05, mu_stat 20) on to time 40 at dt 1e-3 (the scenes'
#      step, converged for these fibers), since at time 10 it still relaxes,
#   4. plots the elastic energy against time and writes gallery/realistic/flow_cessation/
#      {flow_cessation.png,summary.json} with the claims.
#   bash gallery/realistic/make_flow_cessation.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/realistic/flow_cessation}
DIR=${DIR:-runs/flow_cessation}
[ -x "$FLOCSIM" ] || { echo "realistic/flow_cessation: build flocsim first (README.md)" >&2; exit 2; }
mkdir -p "$OUT" "$DIR"
[ -f "$DIR/sheared.h5" ] || cp tests/data/fig3a_floc_state.h5 "$DIR/sheared.h5"
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/flow_cessation.toml -o "$DIR" --cores "${CORES:-2}"
echo "realistic/flow_cessation: sweep done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
long=(run scenes/flow_cessation.toml --set initial.file="$DIR/sheared.h5" --set run.strain=40
      --set run.dt=1e-3 --set run.frame_every=1 -o "$DIR/long.h5" --quiet)
if [ ! -f "$DIR/long.json" ]; then
  if [ -f "$DIR/long.h5" ]; then "$FLOCSIM" "${long[@]}" --resume; else "$FLOCSIM" "${long[@]}"; fi
  "$FLOCSIM" analyze "$DIR/long.h5" --json > "$DIR/long.json.part" && mv "$DIR/long.json.part" "$DIR/long.json"
fi
/usr/bin/python3 gallery/realistic/plot_flow_cessation.py "$DIR" --long "$DIR/long.json" --out "$OUT"
