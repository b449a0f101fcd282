#!/usr/bin/env bash
# A sweep goes on past runs the engine stops (exit 3, an instability that a resume would only
# repeat): failed_sweep.toml has a point whose two runs open a joint within two steps. Checks that
# the sweep ends with status 0 and a table; that each stopped run's run.json says failed with the
# engine's reason; that the point's row has no verdict, failed_runs 2 and seeds 0 while the other
# point's row is whole; that a second call runs nothing again; that the report draws the map;
# and that a point with one stopped run of two is pooled over the other (analyze_point.py).
# Usage: failed_sweep_test.sh FLOCSIM WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/common.sh"
start_test failed_sweep_test "$1" "$2" tiny_scene.toml failed_sweep.toml

"$flocsim" sweep run failed_sweep.toml -o out --cores 2 > first.log 2>&1 ||
  fail "the sweep stopped at the failed runs: $(tail -20 first.log)"
[ -f out/sweep.csv ] || fail "no table"
/usr/bin/python3 - <<'PY' || fail "the table or the runs' records are wrong"
import json, os, sys
table = json.load(open("out/sweep.json"))
rows = {r["run.bending"].strip("'"): r for r in table["rows"]}  # TOML text of a string
bad = []
failed, whole = rows["explicit"], rows["implicit"]
if failed["failed_runs"] != 2 or failed["seeds"] != 0 or failed["flocculated"] is not None or failed["n_c"] is not None:
    bad.append(f"failed point: failed_runs {failed['failed_runs']}, seeds {failed['seeds']}, "
               f"flocculated {failed['flocculated']}, n_c {failed['n_c']}")
if whole["failed_runs"] != 0 or whole["seeds"] != 2 or not isinstance(whole["flocculated"], bool):
    bad.append(f"whole point: failed_runs {whole['failed_runs']}, seeds {whole['seeds']}, "
               f"flocculated {whole['flocculated']}")
for run_id in failed["runs"].split():
    record = json.load(open(f"out/runs/{run_id}/run.json"))
    if not record.get("failed") or "joint opened" not in record.get("reason", "") or record.get("exit_status") != 3:
        bad.append(f"run {run_id}: run.json {record}")
    reached = record.get("strain_reached")
    if reached is None or not 0 <= reached < 0.1:
        bad.append(f"run {run_id}: strain reached {record.get('strain_reached')}")
csv_header = open("out/sweep.csv").readline().strip().split(",")
if "failed_runs" not in csv_header:
    bad.append(f"sweep.csv has no failed_runs column: {csv_header}")
for b in bad:
    print("  " + b, file=sys.stderr)
sys.exit(1 if bad else 0)
PY

# A second call: every run has its record, so nothing runs again.
"$flocsim" sweep run failed_sweep.toml -o out --cores 2 > second.log 2>&1 || fail "second call: $(tail -5 second.log)"
for log in out/runs/*/run.log; do
  [ "$(grep -c '^== ' "$log")" -eq 1 ] || fail "$log: a run was started again"
done

"$flocsim" sweep report out > report.log 2>&1 || fail "sweep report: $(cat report.log)"
[ -s out/map.png ] || fail "no map.png"

# One stopped run of two: the point is the other run's analysis, with the stopped one listed.
whole_runs=$(/usr/bin/python3 -c 'import json; print(" ".join(r["runs"] for r in json.load(open("out/sweep.json"))["rows"] if "implicit" in r["run.bending"]))')
failed_run=$(/usr/bin/python3 -c 'import json; print([r["runs"] for r in json.load(open("out/sweep.json"))["rows"] if "explicit" in r["run.bending"]][0].split()[0])')
set -- $whole_runs
python3 "$here/../../workflow/scripts/analyze_point.py" "$flocsim" mixed.json "out/runs/$1" "out/runs/$failed_run"
"$flocsim" analyze "out/runs/$1/run.h5" --json > alone.json
/usr/bin/python3 - "$failed_run" <<'PY' || fail "a point with one stopped run is not the other run's analysis"
import json, sys
mixed, alone = json.load(open("mixed.json")), json.load(open("alone.json"))
listed = mixed.pop("runs_failed", [])
ok = mixed == alone and [r["run"] for r in listed] == [sys.argv[1]] and "joint opened" in listed[0]["reason"]
sys.exit(0 if ok else 1)
PY
echo "failed_sweep_test: the sweep went on past 2 stopped runs; their point has no verdict, the other is whole"
