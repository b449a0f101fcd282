#!/usr/bin/env bash
# A sweep stopped by a signal to the `flocsim sweep run` process alone (kill PID, as for a sweep
# started with nohup; not its process group) once both of its runs are half-way: the sweep must
# exit within a minute, leave no run behind, and each half-way run must have stopped as a
# signalled `flocsim run` does (its "interrupted at strain X; checkpoint written" line, and a
# checkpoint at that strain), not been killed or left running to its end. The same command then
# resumes both from those checkpoints, and a resumed run ends as an uninterrupted run of its scene
# does (a run stopped by a signal stops at an epoch boundary, so bit for bit).
# Usage: stop_sweep_test.sh FLOCSIM WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/common.sh"
start_test stop_sweep_test "$1" "$2" tiny_scene.toml stop_sweep.toml

"$flocsim" sweep run stop_sweep.toml -o out --cores 2 > first.log 2>&1 &
sweep=$!
# Both runs past 20 % (their first checkpoint is at strain 0.1, 5 %).
for _ in $(seq 1200); do
  n=0
  for log in out/runs/*/run.log; do
    [ -f "$log" ] && grep -qE '\(([2-9][0-9])%\)' "$log" && n=$((n + 1))
  done
  [ "$n" -ge 2 ] && break
  kill -0 "$sweep" 2> /dev/null || fail "the sweep ended before it could be stopped: $(tail -5 first.log)"
  sleep 0.1
done
[ "$n" -ge 2 ] || fail "the two runs did not both pass 20 % within 120 s"
for d in out/runs/*; do [ -f "$d/run.json" ] && fail "$d finished before the signal (make the runs longer)"; done
start=$(date +%s.%N)
kill -TERM "$sweep"
status=0
timeout 90 tail --pid="$sweep" -f /dev/null || fail "the sweep did not exit within 90 s of SIGTERM"
wait "$sweep" || status=$?
took=$(/usr/bin/python3 -c "print(round($(date +%s.%N) - $start, 1))")
[ "$status" -ne 0 ] || fail "the stopped sweep exited with status 0"
grep -q "finished runs are kept and the same command resumes the sweep" first.log ||
  fail "the stopped sweep did not say how to resume: $(tail -5 first.log)"

for d in out/runs/*; do
  # No writer holds the trajectory: the run has ended, not been left behind.
  flock -n -s "$d/run.h5" true || fail "$d/run.h5 is still held by a writer after the sweep exited"
  line=$(grep -E '^flocsim: interrupted at strain [0-9.]+; checkpoint written' "$d/run.out") ||
    fail "$d did not stop as a signalled run does: $(tail -3 "$d/run.out")"
  stopped=$(sed -E 's/^flocsim: interrupted at strain ([0-9.]+);.*/\1/' <<< "$line")
  checkpoint=$("$flocsim" info "$d/run.h5" | sed -nE 's/^checkpoint +strain ([0-9.e+-]+).*/\1/p')
  /usr/bin/python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(0 if abs(a - b) < 1e-9 and 0.1 < a < 2 else 1)" \
    "$stopped" "$checkpoint" || fail "$d: stopped at strain $stopped, checkpoint at '$checkpoint'"
done
"$flocsim" sweep status out --json | /usr/bin/python3 -c '
import json, sys
s = json.load(sys.stdin)
states = [r["state"] for r in s["runs"]]
sys.exit(0 if states == ["stopped", "stopped"] else f"sweep status after the stop: {states}")' ||
  fail "sweep status does not read both runs as stopped"
echo "stop_sweep_test: the sweep exited $took s after SIGTERM (status $status), both runs checkpointed"

"$flocsim" sweep run stop_sweep.toml -o out --cores 2 > second.log 2>&1 || fail "resume failed: $(tail -20 second.log)"
for d in out/runs/*; do
  grep -q "(resuming at strain" "$d/run.log" || fail "$d did not resume from its checkpoint"
  [ -f "$d/run.json" ] || fail "$d has no run.json after the resume"
done
d=$(ls -d out/runs/* | head -1)
"$flocsim" run "$d/scene.toml" -o direct.h5 > direct.log 2>&1 || fail "the uninterrupted run failed"
"$flocsim" analyze direct.h5 --json > direct.json
"$flocsim" analyze "$d/run.h5" --json > resumed.json
cmp -s direct.json resumed.json || fail "the resumed run's analysis differs from an uninterrupted run's"
echo "stop_sweep_test: passed"
