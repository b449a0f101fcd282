#!/usr/bin/env bash
# CI-sized versions of the Fig. 6 and Fig. 7 studies run through the sweep and their gallery plots.
# Fig. 6 (fig6_search_sweep.toml: a bisection on nL^3 per stiffness of the tiny scene):
# threshold.png drawn; each stiffness's bracket kind agrees with the sweep table's verdicts at the
# search's two ends, and its points are the table's. Fig. 7 (fig7_map_sweep.toml: 2 x 2 points): both pictures drawn; one summary point per sweep point, with the sweep table's verdict,
# b/R_U by Eq. 9 against hand values (l = 15 b: 0 and (2/15) tan(0.2) = 0.0270280), nL^3 and the
# crowding factor (pi/6) nL^3, and <n_c> equal to the run's own `flocsim analyze` (the same frames
# of the same trajectory, so to round-off); four claims, each decided or null. Then the same map
# with one point's analysis missing: `sweep collect` refuses it, `--partial` gives the interim
# table, and the plot draws the other three points and lists the missing one.
# Fig. 8 (fig8_kinetic_sweep.toml: (mu_stat, mu_kin) = (20, 0) and (20, 20)): both pictures drawn;
# one summary point per sweep point with the table's verdict and g over 0.02-0.2 L, and <n_c>
# equal to the run's own `flocsim analyze`; five claims, the mu_min one undecided without its
# bisection. The Sec. 3.2, Fig. 9 and Fig. 13 studies likewise (mu_range_sweep.toml,
# fig9_gr_sweep.toml, fig13_joints_sweep.toml: two points each, Fig. 13's with a joint kind and
# mu_stat = inf as sweep values): picture drawn, one summary point per table row with its verdict,
# every Fig. 13 point named as its case, the claims decided or null, and (where flocsim renders)
# the last frame of each Fig. 13 case drawn.
# Usage: study_plots_test.sh FLOCSIM WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
source "$here/common.sh"
start_test study_plots_test "$1" "$2" tiny_scene.toml fig7_map_sweep.toml fig6_search_sweep.toml \
  fig8_kinetic_sweep.toml mu_range_sweep.toml fig9_gr_sweep.toml fig13_joints_sweep.toml
"$flocsim" sweep run fig7_map_sweep.toml -o map --cores 2 > sweep.log 2>&1 ||
  fail "the sweep failed: $(tail -20 sweep.log)"
/usr/bin/python3 "$source_dir/gallery/fig7-curvature/plot_fig7.py" map --contacts-at 10 --out out \
  > plot.log 2>&1 || fail "plot_fig7.py failed: $(cat plot.log)"
/usr/bin/python3 - "$flocsim" <<'PY'
import json, math, os, subprocess, sys
flocsim = sys.argv[1]
problems = []
for picture in ("out/curvature_map.png", "out/n_c.png"):
    if not (os.path.exists(picture) and os.path.getsize(picture) > 1000):
        problems.append(f"{picture} not drawn")
summary = json.load(open("out/summary.json"))
rows = {r["point"]: r for r in json.load(open("map/sweep.json"))["rows"]}
points = summary["points"]
if len(points) != 4 or {p["point"] for p in points} != set(rows):
    problems.append(f"{len(points)} summary points for {len(rows)} sweep points")
hand = {0.0: 0.0, 0.8: 0.0270280}  # (2/l) tan(theta_eq/4), l = 15 b
for p in points:
    r = rows.get(p["point"], {})
    if p["flocculated"] != r.get("flocculated"):
        problems.append(f"{p['point']}: verdict {p['flocculated']}, table {r.get('flocculated')}")
    if abs(p["b_over_R_U"] - hand[p["theta_eq"]]) > 5e-7:
        problems.append(f"{p['point']}: b/R_U {p['b_over_R_U']} for theta_eq {p['theta_eq']}")
    if p["nL3"] != r.get("suspension.concentration") or \
            abs(p["crowding_factor"] - math.pi / 6 * p["nL3"]) > 1e-12:
        problems.append(f"{p['point']}: nL^3 {p['nL3']} / crowding factor {p['crowding_factor']}")
    run = r["runs"].split()[0]
    out = subprocess.run([flocsim, "analyze", f"map/runs/{run}/run.h5", "--json"],
                         capture_output=True, text=True, check=True).stdout
    n_c = json.loads(out)["n_c"]
    if abs(p["n_c"] - n_c) > 1e-9 * max(1.0, abs(n_c)):
        problems.append(f"{p['point']}: <n_c> {p['n_c']} against analyze's {n_c}")
claims = summary["claims"]
if len(claims) != 4 or any(c["agrees"] not in (True, False, None) for c in claims):
    problems.append(f"claims: {claims}")
if problems:
    print("study_plots_test: FAIL:\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print("study_plots_test: passed; " + "; ".join(f"{c['claim']}: {c['agrees']}" for c in claims))
PY

# An interim map: one point's analysis taken away, the table collected --partial, the plot
# draws the other three and lists the missing one.
cp -r map interim
missing=$(ls interim/points | head -1)
rm "interim/points/$missing"
"$flocsim" sweep collect interim > /dev/null 2>&1 &&
  fail "collect took a sweep with a point missing"
"$flocsim" sweep collect interim --partial > collect.log 2>&1 ||
  fail "collect --partial failed: $(cat collect.log)"
/usr/bin/python3 "$source_dir/gallery/fig7-curvature/plot_fig7.py" interim --contacts-at 10 \
  --out out_interim > plot_interim.log 2>&1 ||
  fail "plot_fig7.py on the interim table: $(cat plot_interim.log)"
/usr/bin/python3 - "${missing%.json}" <<'PY'
import json, sys
s = json.load(open("out_interim/summary.json"))
if len(s["points"]) != 3 or s["missing_points"] != [sys.argv[1]] or \
        sys.argv[1] in {p["point"] for p in s["points"]}:
    print(f"study_plots_test: FAIL: interim summary {len(s['points'])} points, missing "
          f"{s['missing_points']}, expected 3 and [{sys.argv[1]}]", file=sys.stderr)
    sys.exit(1)
print("study_plots_test: interim table passed")
PY

"$flocsim" sweep run fig6_search_sweep.toml -o search --cores 2 > search.log 2>&1 ||
  fail "the Fig. 6 sweep failed: $(tail -20 search.log)"
/usr/bin/python3 "$source_dir/gallery/fig6-stiffness/plot_fig6.py" search --out out6 > plot6.log 2>&1 ||
  fail "plot_fig6.py failed: $(cat plot6.log)"
/usr/bin/python3 - <<'PY'
import json, os, sys
problems = []
if not (os.path.exists("out6/threshold.png") and os.path.getsize("out6/threshold.png") > 1000):
    problems.append("out6/threshold.png not drawn")
summary = json.load(open("out6/summary.json"))
rows = json.load(open("search/sweep.json"))["rows"]
verdict = {(r["fiber.stiffness"], r["suspension.concentration"]): r["flocculated"] for r in rows}
ts = summary["thresholds"]
if sorted(t["stiffness"] for t in ts) != [0.001, 0.05]:
    problems.append(f"thresholds for stiffnesses {[t['stiffness'] for t in ts]}")
for t in ts:
    low, high = verdict[(t["stiffness"], 6)], verdict[(t["stiffness"], 14)]
    expected = "none" if not low and not high else "below" if low and high else "bracket"
    if t["kind"] != expected:
        problems.append(f"S_eff {t['stiffness']}: kind {t['kind']}, ends flocculated {low}, {high}")
    tried = sorted(p["nL3"] for p in t["points"])
    table = sorted(c for (s, c) in verdict if s == t["stiffness"])
    if tried != table:
        problems.append(f"S_eff {t['stiffness']}: points at {tried}, the table has {table}")
if [t["inverse_stiffness"] for t in ts] != sorted(t["inverse_stiffness"] for t in ts):
    problems.append("thresholds not in order of 1/S_eff")
if len(summary["claims"]) != 2:
    problems.append(f"claims: {summary['claims']}")
if problems:
    print("study_plots_test: FAIL (Fig. 6):\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print("study_plots_test: Fig. 6 passed; " + "; ".join(f"{t['stiffness']}: {t['kind']}" for t in ts))
PY

"$flocsim" sweep run fig8_kinetic_sweep.toml -o kinetic --cores 2 > kinetic.log 2>&1 ||
  fail "the Fig. 8 sweep failed: $(tail -20 kinetic.log)"
/usr/bin/python3 "$source_dir/gallery/fig8-kinetic/plot_fig8.py" kinetic --out out8 > plot8.log 2>&1 ||
  fail "plot_fig8.py failed: $(cat plot8.log)"
/usr/bin/python3 - "$flocsim" <<'PY'
import json, os, subprocess, sys
flocsim = sys.argv[1]
problems = []
for picture in ("out8/g_r.png", "out8/n_c.png"):
    if not (os.path.exists(picture) and os.path.getsize(picture) > 1000):
        problems.append(f"{picture} not drawn")
summary = json.load(open("out8/summary.json"))
rows = {r["point"]: r for r in json.load(open("kinetic/sweep.json"))["rows"]}
points = summary["points"]
if sorted((p["mu_stat"], p["mu_kin"]) for p in points) != [(20.0, 0.0), (20.0, 20.0)] or \
        {p["point"] for p in points} != set(rows):
    problems.append(f"summary points {[(p['mu_stat'], p['mu_kin']) for p in points]} for {len(rows)} sweep points")
for p in points:
    r = rows.get(p["point"], {})
    if p["flocculated"] != r.get("flocculated") or p["g_002_02L"] != r.get("g_002_02L"):
        problems.append(f"{p['point']}: verdict / g band {p['flocculated']}, {p['g_002_02L']}; table "
                        f"{r.get('flocculated')}, {r.get('g_002_02L')}")
    out = subprocess.run([flocsim, "analyze", f"kinetic/runs/{p['runs'][0]}/run.h5", "--json"],
                         capture_output=True, text=True, check=True).stdout
    n_c = json.loads(out)["n_c"]
    if abs(p["n_c"] - n_c) > 1e-9 * max(1.0, abs(n_c)):
        problems.append(f"{p['point']}: <n_c> {p['n_c']} against analyze's {n_c}")
claims = summary["claims"]
if len(claims) != 5 or any(c["agrees"] not in (True, False, None) for c in claims) or \
        claims[-1]["agrees"] is not None:
    problems.append(f"claims: {claims}")
if problems:
    print("study_plots_test: FAIL (Fig. 8):\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print("study_plots_test: Fig. 8 passed; " + "; ".join(f"{c['claim']}: {c['agrees']}" for c in claims))
PY

# The Sec. 3.2, Fig. 9 and Fig. 13 studies: sweep, plot, and the summary against the table.
for study in "mu_range_sweep.toml mu-range/plot_mu_range.py mu_range.png 4" \
             "fig9_gr_sweep.toml fig9-attraction/plot_fig9.py g_r.png 4" \
             "fig13_joints_sweep.toml fig13-joints/plot_fig13.py g_r.png 6"; do
  read -r sweep script picture claims <<< "$study"
  dir=${sweep%_sweep.toml}
  "$flocsim" sweep run "$sweep" -o "$dir" --cores 2 > "$dir.log" 2>&1 ||
    fail "the sweep $sweep failed: $(tail -20 "$dir.log")"
  render=()
  [ "$dir" = fig13_joints ] && "$flocsim" render --help > /dev/null 2>&1 && render=(--render "$flocsim")
  /usr/bin/python3 "$source_dir/gallery/$script" "$dir" --out "out_$dir" "${render[@]+"${render[@]}"}" \
    > "plot_$dir.log" 2>&1 || fail "$script failed: $(cat "plot_$dir.log")"
  if [ ${#render[@]} -gt 0 ]; then  # Fig. 13's last frames, one per case, three views each
    for case in isotropic pin_b_mu_stat_inf; do
      [ "$(head -c 8 "out_$dir/last_frame_$case.png" | od -An -tx1 | tr -d ' ')" = 89504e470d0a1a0a ] ||
        fail "out_$dir/last_frame_$case.png is not a PNG"
    done
  fi
  /usr/bin/python3 - "$dir" "$picture" "$claims" <<'PY'
import json, os, sys
dir, picture, claims = sys.argv[1], sys.argv[2], int(sys.argv[3])
problems = []
if not (os.path.exists(f"out_{dir}/{picture}") and os.path.getsize(f"out_{dir}/{picture}") > 1000):
    problems.append(f"out_{dir}/{picture} not drawn")
summary = json.load(open(f"out_{dir}/summary.json"))
rows = {r["point"]: r for r in json.load(open(f"{dir}/sweep.json"))["rows"]}
if {p["point"] for p in summary["points"]} != set(rows) or len(summary["points"]) != 2:
    problems.append(f"{len(summary['points'])} summary points for {len(rows)} table rows")
for p in summary["points"]:
    r = rows.get(p["point"], {})
    if p["flocculated"] != r.get("flocculated") or p["g_001L"] != r.get("g_001L"):
        problems.append(f"{p['point']}: {p['flocculated']}, {p['g_001L']}; table {r.get('flocculated')}, "
                        f"{r.get('g_001L')}")
    if dir == "fig13_joints" and p.get("case") not in ("isotropic", "pin (B), mu_stat inf"):
        problems.append(f"{p['point']}: case {p.get('case')}")
if len(summary["claims"]) != claims or any(c["agrees"] not in (True, False, None) for c in summary["claims"]):
    problems.append(f"claims: {summary['claims']}")
if problems:
    print(f"study_plots_test: FAIL ({dir}):\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print(f"study_plots_test: {dir} passed; " + "; ".join(f"{c['agrees']}" for c in summary["claims"]))
PY
done
