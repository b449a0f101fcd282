#!/usr/bin/env python3
"""A sweep point's pooled analysis: `flocsim analyze --json` of the trajectories of its runs,
leaving out the runs the engine stopped (run.json {"failed": true, ...}, scripts/run_point.sh).
The analysis then lists those runs under "runs_failed"; a point whose runs all failed gets
{"failed": true, "runs_failed": [...]} and no verdict.

Usage: analyze_point.py FLOCSIM OUTPUT RUN_DIR [RUN_DIR ...]
"""
import json
import os
import subprocess
import sys


def main():
    flocsim, output, run_dirs = sys.argv[1], sys.argv[2], sys.argv[3:]
    trajectories, failed = [], []
    for run_dir in run_dirs:
        with open(os.path.join(run_dir, "run.json")) as f:
            run = json.load(f)
        if run.get("failed"):
            failed.append({"run": os.path.basename(os.path.normpath(run_dir)),
                           "reason": run.get("reason"), "strain_reached": run.get("strain_reached")})
        else:
            trajectories.append(os.path.join(run_dir, "run.h5"))
    if trajectories:
        done = subprocess.run([flocsim, "analyze", *trajectories, "--json"], stdout=subprocess.PIPE, check=True)
        text = done.stdout.decode()  # analyze's own JSON, as it printed it
        if failed:
            analysis = json.loads(text)
            analysis["runs_failed"] = failed
            text = json.dumps(analysis) + "\n"
    else:
        text = json.dumps({"failed": True, "runs_failed": failed}) + "\n"
    with open(output + ".part", "w") as f:
        f.write(text)
    os.replace(output + ".part", output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
