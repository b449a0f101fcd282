#!/usr/bin/env bash
# Draws the star at strain 0, 50 and 100 for the two runs at the ends of one bisection bracket
# of a star sweep: FRAMES/intact (mu_stat at the bracket's upper end) and FRAMES/dispersed (its
# lower end), for plot_star.py --frames FRAMES.
#   draw_bracket.sh FLOCSIM SWEEP_DIR S_EFF FRAMES
set -euo pipefail
flocsim=$1 dir=$2 s_eff=$3 frames=$4
read -r intact dispersed < <(/usr/bin/python3 - "$dir" "$s_eff" <<'PY'
import json, sys
d, s_eff = sys.argv[1], float(sys.argv[2])
search = json.load(open(f"{d}/search.json"))
plan = json.load(open(f"{d}/plan.json"))
runs = {p["id"]: p["runs"][0]["id"] for p in plan["points"]}
one = next(s for s in search["searches"] if s["values"]["fiber.stiffness"] == s_eff)
point = {r["value"]: r["point"] for rnd in one["rounds"] for r in rnd}
print(f"{d}/runs/{runs[point[one['high']]]}/run.h5", f"{d}/runs/{runs[point[one['low']]]}/run.h5")
PY
)
for name in intact dispersed; do
  file=${!name}
  "$flocsim" render "$file" --frames 0:100:50 --view flow-gradient --color fiber --size 520x520 \
    --out "$frames/$name" > /dev/null
done
