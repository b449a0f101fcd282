#!/usr/bin/env bash
# The CI sweep (tiny_sweep.toml, 2 x 2 points x 2 seeds) through Slurm: starts a one-node cluster
# on this machine (scripts/slurm-one-node.sh), runs `flocsim sweep run --slurm` with the shipped
# profile, checks that every run was a Slurm job and that the table agrees with the runs' own
# `flocsim analyze` (check_table.py), and stops the cluster.
# Exit 77 (skipped, reason printed) where Slurm cannot start here, e.g. not root or no slurm-wlm.
# Usage: slurm_sweep_test.sh FLOCSIM WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cluster_script="$here/../../scripts/slurm-one-node.sh"
source "$here/common.sh"
start_test slurm_sweep_test "$1" "$2" tiny_scene.toml tiny_sweep.toml

status=0
bash "$cluster_script" start "$work/slurm" || status=$?
if [ "$status" -eq 77 ]; then
  echo "slurm_sweep_test: SKIPPED: Slurm cannot start on this machine (reason above)"
  exit 77
fi
[ "$status" -eq 0 ] || fail "scripts/slurm-one-node.sh start exited $status"
trap 'bash "$cluster_script" stop "$work/slurm" > /dev/null' EXIT
export SLURM_CONF="$work/slurm/slurm.conf"

start=$(date +%s.%N)
"$flocsim" sweep run tiny_sweep.toml -o out --slurm > sweep.log 2>&1 ||
  fail "the Slurm sweep failed: $(tail -20 sweep.log)"
end=$(date +%s.%N)

runs=0
for d in out/runs/*/; do
  runs=$((runs + 1))
  grep -q "Slurm job [0-9]" "$d/run.log" || fail "$d did not run as a Slurm job: $(head -3 "$d/run.log")"
  compgen -G "$d/slurm-*.out" > /dev/null || fail "$d has no slurm-<job>.out"
done
[ "$runs" -eq 8 ] || fail "$runs run folders, expected 8"
/usr/bin/python3 "$here/check_table.py" "$flocsim" out 4 2
echo "slurm_sweep_test: passed; the sweep through Slurm took $(/usr/bin/python3 -c "print(round($end - $start, 1))") s"
