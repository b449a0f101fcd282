#!/usr/bin/env bash
# A Fig. 3(a) floc forming, from placement on (issue: Fig. 3 settled, items 5 and 6):
#   1. runs scenes/fig3a.toml with run.seed = 1 to its strain (runs/fig3a_forming.h5; resumed
#      where a trajectory was started, left as it is when finished),
#   2. analyses it and any further Fig. 3(a) runs given in SERIES (their flocs against strain),
#   3. draws every frame coloured by tracked floc, each captioned with its strain and g(0.01L)
#      and g(0.02-0.2L) over the preceding 50 strain units (runs/fig3a_forming_frames/, not in
#      git), and frames.mp4 from them where ffmpeg exists,
#   4. writes gallery/fig3-forming/forming_sheet.png (8 of the frames), flocs_over_strain.png
#      and summary.json, which ends in the claims list.
# Environment: FLOCSIM (the binary), RUNS (trajectories), SERIES (more .h5 files of Fig. 3(a),
# e.g. other seeds), LABELS (comma-separated legend entries, the drawn run first; default the
# file names), FORMING (use this trajectory instead of running step 1). Extra arguments go to
# `flocsim run`, e.g. --set run.strain=60 for a preview.
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
RUNS=${RUNS:-runs}
OUT=${OUT:-gallery/fig3-forming}
mkdir -p "$RUNS" "$OUT"
[ -x "$FLOCSIM" ] || { echo "make.sh: build flocsim first (README.md)" >&2; exit 2; }

forming=${FORMING:-$RUNS/fig3a_forming.h5}
if [ -z "${FORMING:-}" ]; then
  resume=()
  [ -f "$forming" ] && resume=(--resume)
  start=$(date +%s)
  "$FLOCSIM" run scenes/fig3a.toml -o "$forming" "${resume[@]}" --set render.snapshots=none "$@" \
    >> "$RUNS/fig3a_forming.log" 2>&1
  echo "make.sh: run done in $(( $(date +%s) - start )) s (log: $RUNS/fig3a_forming.log)"
fi

jsons=("$OUT/forming.json")
labels="drawn: $(basename "$forming")"
"$FLOCSIM" analyze "$forming" --json > "$OUT/forming.json"
k=1
for f in ${SERIES:-}; do
  "$FLOCSIM" analyze "$f" --json > "$OUT/series_$k.json"
  jsons+=("$OUT/series_$k.json")
  labels+=",$(basename "$f")"
  k=$((k + 1))
done

frames_dir="$RUNS/fig3a_forming_frames"
mp4=()
command -v ffmpeg > /dev/null && mp4=(--mp4)
"$FLOCSIM" render "$forming" --frames all --color floc --g-window 50 --size 700x700 --threads 2 \
  --out "$frames_dir" "${mp4[@]}"
# Eight frames spread from placement to the end: the strains nearest 0, 10, 30, 60 and 100,
# then three spread evenly over the rest of the run.
picks=$(/usr/bin/python3 gallery/fig3-forming/pick_frames.py "$OUT/forming.json")
"$FLOCSIM" sheet "$forming" --frames "$picks" --color floc --g-window 50 --size 600x600 \
  --columns 4 -o "$OUT/forming_sheet.png"
/usr/bin/python3 gallery/fig3-forming/plot_floc_series.py "${jsons[@]}" --labels "${LABELS:-$labels}" \
  --out "$OUT"
