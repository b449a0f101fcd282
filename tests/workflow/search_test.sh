#!/usr/bin/env bash
# The threshold search of `flocsim sweep run` (search_sweep.toml): rounds of bisection, each a
# Snakemake run of one new point, until the bracket is narrower than the width. The verdict of
# every point changes at the g(first bin) of the suspension, so the final bracket must hold that
# value, read here from the runs' own `flocsim analyze`. Then the same on a grid
# (search_grid_sweep.toml): one bisection per first-bin width, each holding its own g.
# Usage: search_test.sh FLOCSIM WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/common.sh"
start_test search_test "$1" "$2" tiny_scene.toml search_sweep.toml search_grid_sweep.toml
# Snakemake told to stop short of the round (here --dry-run; so too targets of one run): the
# search says so and ends without an error, judging nothing.
"$flocsim" sweep run search_sweep.toml -o out --cores 2 --snakemake-arg=--dry-run > dry.log 2>&1 ||
  fail "a dry run of the search failed: $(tail -5 dry.log)"
grep -q "not analysed yet" dry.log ||
  fail "a dry run did not say that the round waits: $(tail -5 dry.log)"
"$flocsim" sweep run search_sweep.toml -o out --cores 2 > search.log 2>&1 ||
  fail "the search failed: $(tail -20 search.log)"
grep "the verdict changes" search.log
/usr/bin/python3 - "$flocsim" <<'PY'
import json, math, subprocess, sys
flocsim = sys.argv[1]
s = json.load(open("out/search.json"))
rows = json.load(open("out/sweep.json"))["rows"]
problems = []
run = rows[0]["runs"].split()[0]
g = json.loads(subprocess.run([flocsim, "analyze", f"out/runs/{run}/run.h5", "--json"],
                              capture_output=True, text=True, check=True).stdout)["g_001L"]
if not s["found"]:
    problems.append(f"no threshold found: {s}")
else:
    lo, hi = s["low"], s["high"]
    # flocculated = "below": flocculated at lo (g >= lo), homogeneous at hi (g < hi).
    if not (lo <= g < hi):
        problems.append(f"bracket ({lo}, {hi}] does not hold g(first bin) = {g}")
    if not hi - lo < 0.3:
        problems.append(f"bracket width {hi - lo} >= 0.3")
    # Bisection halves the bracket each round: round 0 (the ends) + ceil(log2(3.95 / 0.3)) rounds.
    expected = 1 + math.ceil(math.log2((4.0 - 0.05) / 0.3))
    if len(s["rounds"]) != expected:
        problems.append(f"{len(s['rounds'])} rounds, bisection takes {expected}")
    if len(rows) != expected + 1:
        problems.append(f"{len(rows)} rows in the table, expected one per point: {expected + 1}")
for r in rows:
    if r["flocculated"] != (g >= r["analysis.g_threshold"]):
        problems.append(f"threshold {r['analysis.g_threshold']}: verdict {r['flocculated']} but g = {g}")
    if r["g_001L"] != g:
        problems.append(f"threshold {r['analysis.g_threshold']}: g_001L {r['g_001L']} differs from {g}")
if problems:
    print("search_test: FAIL:\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print(f"search_test: passed; g(first bin) = {g:.4f} in ({s['low']}, {s['high']}] after {len(s['rounds'])} rounds")
PY

"$flocsim" sweep run search_grid_sweep.toml -o grid --cores 2 > search_grid.log 2>&1 ||
  fail "the grid search failed: $(tail -20 search_grid.log)"
/usr/bin/python3 - "$flocsim" <<'PY'
import json, math, subprocess, sys
flocsim = sys.argv[1]
s = json.load(open("grid/search.json"))
rows = json.load(open("grid/sweep.json"))["rows"]
problems = []
if s.get("verdict") != "flocculated" or s.get("side") != "below" or len(s.get("searches", [])) != 2:
    problems.append(f"expected two searches of 'flocculated' below the threshold: {s}")
expected_rounds = 1 + math.ceil(math.log2((4.0 - 0.05) / 0.3))
for one in s.get("searches", []):
    width = one["values"]["analysis.bin_width"]
    mine = [r for r in rows if r["analysis.bin_width"] == width]
    run = mine[0]["runs"].split()[0]
    g = json.loads(subprocess.run([flocsim, "analyze", f"grid/runs/{run}/run.h5", "--json"],
                                  capture_output=True, text=True, check=True).stdout)["g_001L"]
    if not one["found"] or not (one["low"] <= g < one["high"]) or not one["high"] - one["low"] < 0.3:
        problems.append(f"bin width {width}: bracket {one} does not hold g(first bin) = {g} within 0.3")
    if len(one["rounds"]) != expected_rounds or len(mine) != expected_rounds + 1:
        problems.append(f"bin width {width}: {len(one['rounds'])} rounds and {len(mine)} points, "
                        f"bisection takes {expected_rounds} rounds and {expected_rounds + 1} points")
    for r in mine:
        if r["flocculated"] != (g >= r["analysis.g_threshold"]):
            problems.append(f"bin width {width}, threshold {r['analysis.g_threshold']}: verdict {r['flocculated']}, g = {g}")
gs = {one["values"]["analysis.bin_width"]: (one["low"], one["high"]) for one in s.get("searches", [])}
if len(set(gs.values())) < 2:
    problems.append(f"both widths gave the same bracket {gs}: the grid did not separate them")
if problems:
    print("search_test: FAIL (grid):\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print(f"search_test: grid passed; brackets {gs}")
PY
