#!/usr/bin/env bash
# What the sweep workflow costs beyond the runs: the CI sweep (tests/workflow/tiny_sweep.toml,
# 4 points x 2 seeds = 8 runs of 2000 steps) three ways, each from an empty directory:
#   direct  the same flocsim commands the workflow runs (run + analyze per run, 2 at a time with
#           xargs -P 2, then the pooled analyze of each point), no workflow engine;
#   local   flocsim sweep run --cores 2 (Snakemake on this machine);
#   slurm   flocsim sweep run --slurm on a one-node Slurm cluster (scripts/slurm-one-node.sh;
#           skipped where Slurm cannot start). Snakemake polls cluster jobs every 10 s, or every
#           1 s with CI=true in the environment: both are measured.
# Prints wall times and (sweep - direct) / runs, the overhead per run.
# Usage: bash bench/sweep_overhead.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
flocsim=$(cd "${1:-$root/build}" && pwd)/flocsim
work=${2:-/tmp/flocsim_sweep_overhead}
rm -rf "$work"
mkdir -p "$work"
cd "$work"
cp "$root/tests/workflow/tiny_scene.toml" "$root/tests/workflow/tiny_sweep.toml" .
now() { date +%s.%N; }
seconds() { /usr/bin/python3 -c "print(f'{$2 - $1:.1f}')"; }

# The runs and points of the sweep, as the workflow would lay them out.
"$flocsim" sweep expand tiny_sweep.toml --json > plan.json
"$flocsim" sweep run tiny_sweep.toml -o scenes --snakemake-arg=--dry-run > /dev/null 2>&1
runs=$(/usr/bin/python3 -c "import json; print(' '.join(r['id'] for p in json.load(open('plan.json'))['points'] for r in p['runs']))")
n=$(echo $runs | wc -w)

t0=$(now)
mkdir -p direct
for r in $runs; do mkdir -p direct/$r && cp scenes/runs/$r/scene.toml direct/$r/; done
printf '%s\n' $runs | xargs -P 2 -I{} sh -c \
  "'$flocsim' run direct/{}/scene.toml -o direct/{}/run.h5 > direct/{}/run.log 2>&1 && '$flocsim' analyze direct/{}/run.h5 --json > direct/{}/run.json"
/usr/bin/python3 -c "
import json
for p in json.load(open('plan.json'))['points']:
    print(' '.join('direct/%s/run.h5' % r['id'] for r in p['runs']))" |
  while read -r files; do "$flocsim" analyze $files --json > /dev/null; done
t1=$(now)
direct=$(seconds "$t0" "$t1")
echo "direct: $n runs, flocsim run + analyze, 2 at a time: $direct s"

t0=$(now)
"$flocsim" sweep run tiny_sweep.toml -o local --cores 2 > local.log 2>&1
t1=$(now)
local_s=$(seconds "$t0" "$t1")
echo "local:  flocsim sweep run --cores 2: $local_s s, overhead $(/usr/bin/python3 -c "print(f'{($local_s - $direct) / $n:.2f}')") s per run"

status=0
bash "$root/scripts/slurm-one-node.sh" start "$work/slurm" > slurm-start.log 2>&1 || status=$?
if [ "$status" -ne 0 ]; then
  echo "slurm:  skipped: $(tail -1 slurm-start.log)"
  exit 0
fi
trap 'bash "$root/scripts/slurm-one-node.sh" stop "$work/slurm" > /dev/null' EXIT
export SLURM_CONF="$work/slurm/slurm.conf"
for ci in "" true; do
  t0=$(now)
  CI=$ci "$flocsim" sweep run tiny_sweep.toml -o "slurm$ci" --slurm > "slurm$ci.log" 2>&1
  t1=$(now)
  s=$(seconds "$t0" "$t1")
  poll=10
  [ -n "$ci" ] && poll=1
  echo "slurm:  flocsim sweep run --slurm (CI=${ci:-unset}, status poll every $poll s): $s s, overhead $(/usr/bin/python3 -c "print(f'{($s - $direct) / $n:.2f}')") s per run"
done
