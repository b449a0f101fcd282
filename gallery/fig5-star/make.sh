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
read -r intact dispersed < <(/usr/bin/python3 - "$DIR" 0.1 <<'PY'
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
  "$FLOCSIM" render "$file" --frames 0:100:50 --view flow-gradient --color fiber --size 520x520 \
    --out "$frames/$name" > /dev/null
done
/usr/bin/python3 gallery/fig5-star/plot_star.py "$DIR" --frames "$frames" --out "$OUT"
