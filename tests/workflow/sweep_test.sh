#!/usr/bin/env bash
# A real sweep through Snakemake: tiny_sweep.toml (2 x 2 points x 2 seeds of tiny_scene.toml) on
# 2 local cores, killed (SIGKILL to flocsim, snakemake and every run) once one run has finished
# and another is half-way, then resumed with the same command. Checks that the finished runs are
# kept as they were, that the half-way run resumed from its checkpoint and ends as an
# uninterrupted run of its scene does, that a third call has nothing to do, and that the table
# agrees with the runs' own `flocsim analyze` (check_table.py). `flocsim sweep status` is read at
# each stage: runs "running" (none "stopped") while the sweep holds the directory, the half-way
# run "stopped" at its strain after the kill, every run "done" at the end.
# Usage: sweep_test.sh FLOCSIM WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/common.sh"
start_test sweep_test "$1" "$2" tiny_scene.toml tiny_sweep.toml
finished_runs() {
  local n=0 f
  for f in out/runs/*/run.json; do [ -f "$f" ] && n=$((n + 1)); done
  echo "$n"
}

# 1. Start, and kill the whole sweep once a run is done and another is at >= 30 % (past its
# checkpoint at strain 0.1 of 0.4).
start=$(date +%s.%N)
setsid "$flocsim" sweep run tiny_sweep.toml -o out --cores 2 > first.log 2>&1 &
leader=$!
# While the sweep runs (once a run has written its log): the directory is held, nothing stopped.
for _ in $(seq 1200); do
  compgen -G "out/runs/*/run.log" > /dev/null && break
  sleep 0.1
done
"$flocsim" sweep status out --json > status_running.json || fail "sweep status failed while running"
half=""
for _ in $(seq 1200); do
  finished=$(finished_runs)
  for log in out/runs/*/run.log; do
    [ -f "$log" ] || continue
    d=$(dirname "$log")
    [ -f "$d/run.json" ] && continue
    grep -qE '\((3[0-9]|[4-9][0-9])%\)' "$log" && half=$d && break
  done
  [ "$finished" -ge 1 ] && [ -n "$half" ] && break
  half=""
  kill -0 "$leader" 2> /dev/null || fail "the sweep ended before it could be killed half-way: $(tail -5 first.log)"
  sleep 0.1
done
[ -n "$half" ] || fail "no run reached 30 % within 120 s"
# Every process of the sweep's session (setsid): the sweep runs snakemake in a process group of
# its own, as a lost node loses them all.
pkill -KILL -s "$leader"
wait "$leader" 2> /dev/null || true
sleep 0.5
# The half-way run: one left without run.json whose trajectory holds a checkpoint past strain 0
# (the one seen at >= 30 %, unless it finished in the moment before the kill).
half=""
for d in out/runs/*; do
  [ -f "$d/run.json" ] || [ ! -f "$d/run.h5" ] && continue
  checkpoint=$("$flocsim" info "$d/run.h5" 2> /dev/null | grep '^checkpoint') || continue
  [[ "$checkpoint" =~ strain\ 0\.[0-9]*[1-9] ]] && half=$d && break
done
[ -n "$half" ] || fail "no half-way run with a checkpoint after the kill"
echo "sweep_test: killed after $(finished_runs) finished runs; $half at its $checkpoint"
"$flocsim" sweep status out --json > status_stopped.json || fail "sweep status failed after the kill"
# With the directory held again (as a resumed sweep holds it before it comes back to the run), the
# half-way run, whose trajectory no one writes, is still stopped.
flock out/.sweep.lock "$flocsim" sweep status out --json > status_held.json ||
  fail "sweep status failed with the directory held"
# --interim analyses the half-way run's trajectory so far: the same numbers as `flocsim analyze`
# of a copy over the window it names (the copy, so that the run's own file stays as the kill left it).
"$flocsim" sweep status out --interim --json > status_interim.json || fail "sweep status --interim failed"
"$flocsim" sweep status out --interim | grep -q "^  $(basename "$half")  seed [0-9]*: strain .* g(0.01L) " ||
  fail "sweep status --interim: no line for $half"
cp "$half/run.h5" interim_copy.h5
[ -f "$half/run.h5.journal" ] && cp "$half/run.h5.journal" interim_copy.h5.journal
interim_from=$(/usr/bin/python3 -c 'import json, sys; r = {r["run"]: r for r in json.load(open("status_interim.json"))["runs"]}[sys.argv[1]]; print(repr(r["interim"]["from_strain"]))' "$(basename "$half")")
"$flocsim" analyze interim_copy.h5 --from "$interim_from" --json > interim_analyze.json ||
  fail "flocsim analyze of the half-way run's copy failed"
/usr/bin/python3 - "$(basename "$half")" <<'PY' || fail "sweep status --interim: see above"
import json, sys
runs = {r["run"]: r for r in json.load(open("status_interim.json"))["runs"]}
i, a = runs[sys.argv[1]]["interim"], json.load(open("interim_analyze.json"))
problems = [f"{k}: interim {i[k]}, analyze {a[k]}" for k in ("g_001L", "n_c", "flocculated", "to_strain")
            if i[k] != a[k]]
problems += [f"done run {r['run']} has interim results" for r in runs.values()
             if r["state"] == "done" and "interim" in r]
if not 0 < i["to_strain"] <= 0.4:
    problems.append(f"interim window ends at strain {i['to_strain']}")
if problems:
    print("sweep_test: FAIL: " + "; ".join(problems), file=sys.stderr)
    sys.exit(1)
PY
/usr/bin/python3 - "$(basename "$half")" "$(finished_runs)" <<'PY' || fail "sweep status: see above"
import json, sys
half, finished = sys.argv[1], int(sys.argv[2])
problems = []
running = json.load(open("status_running.json"))
if not running["running"] or running["counts"]["running"] + running["counts"]["done"] < 1 or \
        running["counts"]["stopped"] != 0:
    problems.append(f"while the sweep ran: running {running['running']}, counts {running['counts']}")
stopped = json.load(open("status_stopped.json"))
runs = {r["run"]: r for r in stopped["runs"]}
if stopped["running"] or len(runs) != 8:
    problems.append(f"after the kill: running {stopped['running']}, {len(runs)} runs")
held = {r["run"]: r for r in json.load(open("status_held.json"))["runs"]}
if held[half]["state"] != "stopped":
    problems.append(f"with the directory held, the half-way run reads {held[half]['state']}")
if runs[half]["state"] != "stopped" or not runs[half].get("strain", 0) > 0 or runs[half].get("strain_target") != 0.4:
    problems.append(f"the half-way run after the kill: {runs[half]}")
if stopped["counts"]["done"] != finished or sum(stopped["counts"].values()) != 8:
    problems.append(f"counts {stopped['counts']} with {finished} runs finished")
for r in runs.values():
    if r["state"] == "done" and r.get("strain") != 0.4:
        problems.append(f"done run {r['run']} at strain {r.get('strain')}")
if problems:
    print("sweep_test: FAIL: " + "; ".join(problems), file=sys.stderr)
    sys.exit(1)
PY
# The finished runs: run.json written and the job closed in Snakemake's books. A kill in the
# moment between a run writing run.json and Snakemake closing its job leaves the output marked
# incomplete (.snakemake/incomplete/<urlsafe base64 of the output path>), and the resumed sweep
# rightly runs that job again.
incomplete() {
  local marker
  marker=$(/usr/bin/python3 -c 'import base64, sys; print(base64.urlsafe_b64encode(sys.argv[1].encode()).decode())' "${1#out/}")
  [ -e "out/.snakemake/incomplete/$marker" ]
}
declare -A kept
for j in out/runs/*/run.json; do
  incomplete "$j" && { echo "sweep_test: $j was written but its job not closed: it may run again"; continue; }
  kept[$j]=$(stat -c %Y.%y "$j")$(md5sum < "$j")
done

# 2. Resume with the same command.
"$flocsim" sweep run tiny_sweep.toml -o out --cores 2 > second.log 2>&1 || fail "resume failed: $(tail -20 second.log)"
end=$(date +%s.%N)
for j in "${!kept[@]}"; do
  [ "${kept[$j]}" = "$(stat -c %Y.%y "$j")$(md5sum < "$j")" ] || fail "$j was rewritten by the resumed sweep"
  attempts=$(grep -c '^== ' "$(dirname "$j")/run.log")
  [ "$attempts" -eq 1 ] || fail "$(dirname "$j") ran $attempts times"
done
grep -q "resuming run.h5 from its checkpoint" "$half/run.log" || fail "$half did not resume from its checkpoint"
grep -q "(resuming at strain" "$half/run.log" || fail "flocsim run did not resume $half"
# Its wall time counts the attempt before the kill (to its checkpoint), not the last job alone.
grep -q "s before this resume" "$half/run.log" || fail "$half: the resumed run lost the wall time before the kill"
[ "$(finished_runs)" -eq 8 ] || fail "$(finished_runs) of 8 runs finished"

# The resumed run ends as an uninterrupted run of the same scene does (analysis of both equal).
"$flocsim" run "$half/scene.toml" -o direct.h5 --quiet > /dev/null
"$flocsim" analyze direct.h5 --json > direct.json
"$flocsim" analyze "$half/run.h5" --json > resumed.json
cmp -s direct.json resumed.json || fail "the resumed run's analysis differs from an uninterrupted run's"

# 3. Nothing left to do.
"$flocsim" sweep run tiny_sweep.toml -o out --cores 2 > third.log 2>&1 || fail "third call failed"
grep -q "Nothing to be done" third.log || fail "a finished sweep ran again: $(grep -m3 'rule ' third.log)"

"$flocsim" sweep status out --json > status_done.json || fail "sweep status failed at the end"
/usr/bin/python3 -c '
import json, sys
s = json.load(open("status_done.json"))
sys.exit(0 if s["counts"]["done"] == 8 and s["points_analysed"] == 4 and not s["running"] else 1)' ||
  fail "sweep status at the end: $(cat status_done.json | head -20)"
/usr/bin/python3 "$here/check_table.py" "$flocsim" out 4 2
"$flocsim" sweep report out > report.log || fail "sweep report failed"
[ -s out/map.png ] && [ -s out/curve.png ] || fail "sweep report drew no map.png / curve.png"
echo "sweep_test: passed; the killed and resumed sweep took $(/usr/bin/python3 -c "print(round($end - $start, 1))") s"
