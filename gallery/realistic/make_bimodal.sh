#!/usr/bin/env bash
# Polydispersity: do the long fibers carry the flocs? A half-and-half mix of 3- and 7-segment
# fibers at the Fig. 3(a) conditions (scenes/fig3a_bimodal.toml) against the monodisperse Fig.
# 3(a), both in the 2 L box to strain 200 at gammadot dt = 1e-3, seeds 1 and 2 each:
#   1. runs the four trajectories into runs/bimodal/ (a stopped run resumes from its checkpoint;
#      a finished one is kept), two at a time,
#   2. analyses each over strain 100-200 (`flocsim analyze --json --from 100`),
#   3. writes gallery/realistic/bimodal/{bimodal.png,summary.json} with the claims, and the last
#      frame of the mix's first seed coloured by class (bimodal_last.png).
# About 40 min per run on one core of the 2-core machine; the whole study about 1.5 h.
#   bash gallery/realistic/make_bimodal.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/realistic/bimodal}
DIR=${DIR:-runs/bimodal}
SEEDS=${SEEDS:-"1 2"}
FROM=${FROM:-100}
[ -x "$FLOCSIM" ] || { echo "realistic/bimodal: build flocsim first (README.md)" >&2; exit 2; }
mkdir -p "$OUT" "$DIR"
run_one() {  # scene seed
  local scene=$1 seed=$2 file=$DIR/$1_s$2.h5
  local args=(run "scenes/$scene.toml" -o "$file" --quiet --set run.seed="$seed"
              --set run.strain=200 --set run.frame_every=1 --set render.snapshots=none)
  [ -f "$file.done" ] && return 0
  if [ -f "$file" ]; then "$FLOCSIM" "${args[@]}" --resume; else "$FLOCSIM" "${args[@]}"; fi
  touch "$file.done"
}
export -f run_one
export FLOCSIM DIR
start=$(date +%s)
for seed in $SEEDS; do printf 'fig3a_bimodal %s\nfig3a %s\n' "$seed" "$seed"; done |
  xargs -P "${CORES:-2}" -L 1 bash -c 'run_one "$@"' _
echo "realistic/bimodal: runs done in $(( $(date +%s) - start )) s (finished runs are kept)"
bimodal=() reference=()
for seed in $SEEDS; do
  for scene in fig3a_bimodal fig3a; do
    file=$DIR/${scene}_s$seed.h5
    [ -f "${file%.h5}.json" ] ||
      "$FLOCSIM" analyze "$file" --from "$FROM" --json > "${file%.h5}.json"
  done
  bimodal+=("$DIR/fig3a_bimodal_s$seed.h5")
  reference+=("$DIR/fig3a_s$seed.h5")
done
/usr/bin/python3 gallery/realistic/plot_bimodal.py --bimodal "${bimodal[@]}" \
  --reference "${reference[@]}" --from "$FROM" --out "$OUT"
first=${bimodal[0]}
"$FLOCSIM" render "$first" --frames last --color class --size 900x900 --out "$DIR/last_frame"
cp "$(ls "$DIR"/last_frame/frame_*.png | tail -1)" "$OUT/bimodal_last.png"
