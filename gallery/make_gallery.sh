#!/usr/bin/env bash
# Regenerates the paper's Fig. 3 and Fig. 4 as flocsim reproduces them:
#   1. runs scenes/fig3{a,b,c,d}.toml (2 L box) in two realisations each, run.seed = 1 (the
#      scenes' own, runs/fig3X.h5) and 2 (runs/fig3X_seed2.h5), and the box-size check, fig3a in
#      the 1.5 L box (runs/fig3a_box1.5.h5), all at once (resuming any trajectory already
#      started; a finished one is left as it is),
#   2. analyses each case's two realisations together (`flocsim analyze A B --json`: g(r) pooled
#      over both, the verdict on the pooled g(0.01L), each run's own metrics under "runs"),
#   3. draws the Fig. 3 contact sheet (seed 1) in one colour and coloured by floc, and both
#      realisations of Fig. 3(a) by floc,
#   4. plots the pooled g(r) and each run's <n_c>(strain) (Fig. 4),
#   5. writes gallery/fig3/summary.json, ending in the claims list (gallery/fig3_claims.py).
# Trajectories go to runs/ (not in git). Extra arguments are passed to every `flocsim run`, e.g.
#   bash gallery/make_gallery.sh --set run.strain=50 --set analysis.from_strain=25
# for a short preview (write it elsewhere with OUT=/tmp/preview RUNS=/tmp/preview-runs).
set -euo pipefail
cd "$(dirname "$0")/.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig3}
RUNS=${RUNS:-runs}
mkdir -p "$OUT" "$RUNS"
[ -x "$FLOCSIM" ] || { echo "make_gallery: build flocsim first (README.md)" >&2; exit 2; }

# run_case <output name> <scene> [flocsim run arguments...]
run_case() {
  local name=$1 scene=$2; shift 2
  local file="$RUNS/$name.h5" resume=()
  [ -f "$file" ] && resume=(--resume)
  "$FLOCSIM" run "scenes/$scene.toml" -o "$file" "${resume[@]}" --set render.snapshots=none "$@" \
    >> "$RUNS/$name.log" 2>&1  # appended: a resumed run keeps the earlier parts' lines
}

# All at once: fig3a (the floc) takes longest, and the others share the second core meanwhile.
# One thread each: a run's results do not depend on its thread count.
start=$(date +%s)
pids=()
for name in fig3a fig3b fig3c fig3d; do
  run_case "$name" "$name" "$@" & pids+=($!)
  run_case "${name}_seed2" "$name" --set run.seed=2 "$@" & pids+=($!)
done
run_case fig3a_box1.5 fig3a --set suspension.box=1.5 "$@" & pids+=($!)
for p in "${pids[@]}"; do wait "$p" || { echo "make_gallery: a run failed, see $RUNS/*.log" >&2; exit 3; }; done
echo "make_gallery: runs done in $(( $(date +%s) - start )) s"

for c in a b c d; do
  "$FLOCSIM" analyze "$RUNS/fig3$c.h5" "$RUNS/fig3${c}_seed2.h5" --json > "$OUT/fig3$c.json"
done
files=("$RUNS"/fig3a.h5 "$RUNS"/fig3b.h5 "$RUNS"/fig3c.h5 "$RUNS"/fig3d.h5)
"$FLOCSIM" sheet "${files[@]}" --color single --size 700x700 -o "$OUT/fig3_sheet.png"
"$FLOCSIM" sheet "${files[@]}" --color floc --size 700x700 -o "$OUT/fig3_sheet_flocs.png"
# The box-size check: Fig. 3(a) in a 1.5 L box and in the scenes' 2 L box, by floc.
"$FLOCSIM" analyze "$RUNS/fig3a_box1.5.h5" --json > "$OUT/fig3a_box1.5.json"
"$FLOCSIM" sheet "$RUNS/fig3a_box1.5.h5" "$RUNS/fig3a.h5" --color floc --size 700x700 \
  --labels "fig3a in a 1.5 L box (68 fibers)" "fig3a in the 2 L box (160 fibers)" \
  -o "$OUT/box_size_flocs.png"
"$FLOCSIM" sheet "$RUNS/fig3a.h5" "$RUNS/fig3a_seed2.h5" --color floc --size 700x700 \
  --labels "fig3a with run.seed = 1" "fig3a with run.seed = 2" -o "$OUT/fig3a_realisations_flocs.png"
/usr/bin/python3 gallery/plot_metrics.py "$OUT"/fig3{a,b,c,d}.json --labels fig3a,fig3b,fig3c,fig3d \
  --out "$OUT"
/usr/bin/python3 - "$OUT" <<'PY'
import json, re, sys
out = sys.argv[1]
summary = {}
KEYS = ("g_001L", "g_001L_pairs", "g_001L_ideal_pairs", "n_c", "eta_sp", "flocculated", "steady",
        "strain_reached", "from_strain", "flocs", "largest_floc_share", "largest_floc_spans_share",
        "close_pairs", "close_pairs_kept")


def wall_time(log_path):
    """Seconds of every part of a run (first start and resumes) as its log reports them, and
    whether that is a lower bound. A part that was killed has no summary line; it counts to its
    last progress line (the rate there is the part's mean), so the total is then a lower bound."""
    try:
        log = open(log_path).read()
    except OSError:
        return None, False
    wall, lower_bound = 0.0, False
    for part in re.split(r"^(?=flocsim run \S+: \d+ fibers)", log, flags=re.M):
        done = re.search(r"^  run +\d+ steps in ([0-9.]+) s", part, re.M)
        start = re.search(r"^flocsim run .*dt ([0-9.e+-]+), to strain.*?(?:resuming at strain ([0-9.e+-]+))?\)?$",
                          part, re.M)
        progress = re.findall(r"^  strain ([0-9.e+-]+) / .*?, ([0-9.]+) steps/s", part, re.M)
        if done:
            wall += float(done.group(1))
        elif start and progress:
            dt, first = float(start.group(1)), float(start.group(2) or 0.0)
            strain, rate = map(float, progress[-1])
            if rate > 0:
                wall += (strain - first) / dt / rate
                lower_bound = True
    return round(wall, 1), lower_bound


for c in "abcd":
    pooled = json.load(open(f"{out}/fig3{c}.json"))
    # The verdict and the Fig. 4 numbers: both realisations pooled.
    entry = {k: pooled[k] for k in ("g_001L", "g_001L_error", "g_001L_pairs", "g_001L_ideal_pairs",
                                    "n_c", "eta_sp", "flocculated", "steady", "seeds",
                                    "close_pairs", "close_pairs_kept")}
    # Beside the verdict (flocsim analyze): g over 0.02-0.2 L, S(k) at the box's lowest wave
    # numbers (mean of its three modes), <n_c> as distinct other fibers; means of the runs with
    # the standard error from their spread.
    entry["box"] = pooled["runs"][0]["box"]  # zeta = side / L
    entry["g_002_02L"] = pooled["g_band"]["mean"]
    entry["g_002_02L_error"] = pooled["g_band"]["error"]
    S = [m["S"] for m in pooled["structure_factor"]]
    entry["S_k_min"] = sum(S) / len(S)
    entry["S_k_min_modes"] = {m["mode"]: [m["S"], m["error"]] for m in pooled["structure_factor"]}
    entry["n_c_fiber_pairs"] = pooled["n_c_fibers"]["mean"]
    entry["n_c_fiber_pairs_error"] = pooled["n_c_fibers"]["error"]
    entry["runs"] = {}
    total, any_lower = 0.0, False
    for seed, run, path in zip(pooled["seeds"], pooled["runs"], pooled["files"]):
        one = {k: run[k] for k in KEYS}
        wall, lower = wall_time(re.sub(r"\.h5$", ".log", path))
        if wall is not None:
            one["wall_s"] = wall
            total += wall
            if lower:
                one["wall_s_lower_bound"] = any_lower = True
        entry["runs"][f"seed{seed}"] = one
    entry["wall_s"] = round(total, 1)
    if any_lower:
        entry["wall_s_lower_bound"] = True
    summary[f"fig3{c}"] = entry
check = json.load(open(f"{out}/fig3a_box1.5.json"))
summary["box_size_check"] = {"scene": "fig3a", "overrides": ["suspension.box=1.5"], "zeta": 1.5, **{k: check[k] for k in (
    "g_001L", "g_001L_pairs", "g_001L_ideal_pairs", "n_c", "eta_sp", "flocculated", "strain_reached", "from_strain", "flocs",
    "largest_floc_spans_share")}}
json.dump(summary, open(f"{out}/summary.json", "w"), indent=2)
print(f"wrote {out}/summary.json")
PY
/usr/bin/python3 gallery/fig3_claims.py "$OUT/summary.json"
