#!/usr/bin/env bash
# One run of a sweep: `flocsim run` of RUN_DIR/scene.toml into RUN_DIR/run.h5 -- resumed from its
# last checkpoint when an earlier attempt was stopped (killed, cancelled, node lost) -- then
# `flocsim analyze --json` of it into RUN_DIR/run.json, the output Snakemake waits for.
# A run the engine stops (exit 3: an instability, which a resume would only repeat) is a result
# too: run.json then says {"failed": true, "reason": ..., "strain_reached": ...}, run.h5 keeps
# its last good checkpoint, and the point is pooled over its other runs. Delete run.json to
# try such a run again (with another engine or scene).
# Usage: run_point.sh FLOCSIM RUN_DIR
set -euo pipefail
flocsim=$1
dir=$2
cd "$dir"
echo "== $(date -u +%FT%TZ) on $(hostname -s)${SLURM_JOB_ID:+, Slurm job $SLURM_JOB_ID}"
resume=()
if [ -f run.h5 ] && checkpoint=$("$flocsim" info run.h5 2>/dev/null | grep '^checkpoint'); then
  echo "resuming run.h5 from its $checkpoint"
  resume=(--resume)
else
  rm -f run.h5 run.h5.journal
fi
set +e
# A signal to the sweep reaches every process of its group: `flocsim run` then checkpoints and
# stops, and tee, ignoring it, stays to pass on what the run writes until then.
"$flocsim" run scene.toml -o run.h5 "${resume[@]+"${resume[@]}"}" 2>&1 |
  (trap '' INT TERM HUP; exec tee run.out)
status=${PIPESTATUS[0]}
set -e
if [ "$status" -eq 3 ]; then
  reason=$(grep '^flocsim: ' run.out | tail -1 | sed 's/^flocsim: //')
  reached=$("$flocsim" info run.h5 2>/dev/null | sed -n 's/^strain reached *\([0-9.e+-]*\).*/\1/p')
  python3 -c 'import json, sys; print(json.dumps({"failed": True, "exit_status": 3, "reason": sys.argv[1],
    "strain_reached": float(sys.argv[2]) if sys.argv[2] else None}))' "$reason" "$reached" > run.json.part
  mv run.json.part run.json
  echo "run stopped by the engine (exit 3): $reason; recorded as failed in run.json"
  exit 0
elif [ "$status" -ne 0 ]; then
  exit "$status"
fi
"$flocsim" analyze run.h5 --json > run.json.part
mv run.json.part run.json
