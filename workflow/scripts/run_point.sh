#!/usr/bin/env bash
# One run of a sweep: `flocsim run` of RUN_DIR/scene.toml into RUN_DIR/run.h5 -- resumed from its
# last checkpoint when an earlier attempt was stopped (killed, cancelled, node lost) -- then
# `flocsim analyze --json` of it into RUN_DIR/run.json, the output Snakemake waits for.
# Usage: run_point.sh FLOCSIM RUN_DIR
set -euo pipefail
flocsim=$1
dir=$2
cd "$dir"
echo "== $(date -u +%FT%TZ) on $(hostname -s)${SLURM_JOB_ID:+, Slurm job $SLURM_JOB_ID}"
if [ -f run.h5 ] && checkpoint=$("$flocsim" info run.h5 2>/dev/null | grep '^checkpoint'); then
  echo "resuming run.h5 from its $checkpoint"
  "$flocsim" run scene.toml -o run.h5 --resume
else
  rm -f run.h5 run.h5.journal
  "$flocsim" run scene.toml -o run.h5
fi
"$flocsim" analyze run.h5 --json > run.json.part
mv run.json.part run.json
