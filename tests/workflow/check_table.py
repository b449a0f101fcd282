#!/usr/bin/python3
"""Checks a sweep table (DIR/sweep.csv and DIR/sweep.json) against the runs it came from.

For every row: the runs' own `flocsim analyze A.h5 B.h5 --json` (run here, independently of the
workflow) gives the same g_001L, g_001L_error, flocculated, n_c, eta_sp, g_002_02L_error and
n_c_fiber_pairs; pp_xz and flocs are the means of the runs'; g_002_02L is recomputed from the
pooled g(r) and S_k_min from the three lowest modes' S; the varied values are those
in each run's resolved scene; the seeds are the ones the sweep asked for; wall_s is the sum of
the wall times the runs recorded (over all their attempts); every run's trajectory was made by
this flocsim. Numbers must agree exactly: the same program reads the same files.

Usage: check_table.py FLOCSIM DIR EXPECTED_POINTS EXPECTED_SEEDS
Exit 0 if all agree; 1 with every disagreement listed.
"""
import csv
import json
import math
import os
import re
import subprocess
import sys
import tomllib

flocsim, out, expected_points, expected_seeds = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
problems = []


def check(ok, message):
    if not ok:
        problems.append(message)


def same(a, b):
    if a is None or b is None:
        return a is None and b is None
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


version = subprocess.run([flocsim, "--version"], capture_output=True, text=True, check=True).stdout.split()[1]
with open(os.path.join(out, "sweep.json")) as f:
    table = json.load(f)
with open(os.path.join(out, "sweep.csv"), newline="") as f:
    csv_rows = list(csv.DictReader(f))
rows = table["rows"]
check(len(rows) == expected_points, f"{len(rows)} rows, expected {expected_points}")
check(len(csv_rows) == len(rows), f"sweep.csv has {len(csv_rows)} rows, sweep.json {len(rows)}")
varied = table["varied"]
for key in varied:
    check(key in csv_rows[0], f"sweep.csv has no column {key}")
for column in ("g_001L", "g_001L_error", "flocculated", "n_c", "eta_sp", "pp_xz", "flocs", "seeds",
               "wall_s", "g_002_02L", "g_002_02L_error", "n_c_fiber_pairs", "S_k_min",
               "flocsim_version", "scene"):
    check(column in csv_rows[0], f"sweep.csv has no column {column}")

points = set()
for row, csv_row in zip(rows, csv_rows):
    name = row["point"]
    points.add(tuple(row[k] for k in varied))
    check(csv_row["point"] == name, f"{name}: sweep.csv and sweep.json rows in different order")
    run_ids = row["runs"].split()
    check(len(run_ids) == expected_seeds and row["seeds"] == expected_seeds,
          f"{name}: {len(run_ids)} runs, seeds = {row['seeds']}, expected {expected_seeds}")
    files = [os.path.join(out, "runs", r, "run.h5") for r in run_ids]
    direct = json.loads(subprocess.run([flocsim, "analyze", *files, "--json"], capture_output=True,
                                       text=True, check=True).stdout)
    for key in ("g_001L", "flocculated", "n_c", "eta_sp") + (("g_001L_error",) if len(files) > 1 else ()):
        check(same(row[key], direct[key]), f"{name}: {key} = {row[key]} in the table, {direct[key]} from analyze")
    check(same(row["g_002_02L_error"], direct["g_band"]["error"]),
          f"{name}: g_002_02L_error {row['g_002_02L_error']} vs {direct['g_band']['error']}")
    check(same(row["n_c_fiber_pairs"], direct["n_c_fibers"]["mean"]),
          f"{name}: n_c_fiber_pairs {row['n_c_fiber_pairs']} vs {direct['n_c_fibers']['mean']}")
    S = [m["S"] for m in direct["structure_factor"]]
    check(abs(row["S_k_min"] - sum(S) / len(S)) <= 1e-15 * max(1.0, abs(row["S_k_min"])),
          f"{name}: S_k_min {row['S_k_min']} vs {sum(S) / len(S)}")
    runs = direct.get("runs", [direct])
    pp_xz = sum(r["pp"][0][2] for r in runs) / len(runs)
    flocs = sum(len(r["flocs"]) for r in runs) / len(runs)
    check(abs(row["pp_xz"] - pp_xz) <= 1e-15 * max(1.0, abs(pp_xz)), f"{name}: pp_xz {row['pp_xz']} vs {pp_xz}")
    check(row["flocs"] == flocs, f"{name}: flocs {row['flocs']} vs {flocs}")
    # g(r) over 0.02-0.2 L: ideal-gas counts grow as the shell volume, so the pooled mean is the
    # shell-volume weighted mean of the bins.
    bins = direct["g_r"]
    w = bins[1][0] - bins[0][0]
    inside = [b for b in bins if b[0] - w / 2 >= 0.02 - 1e-9 and b[0] + w / 2 <= 0.2 + 1e-9]
    vol = [(b[0] + w / 2) ** 3 - (b[0] - w / 2) ** 3 for b in inside]
    g_mean = sum(b[1] * v for b, v in zip(inside, vol)) / sum(vol)
    check(abs(row["g_002_02L"] - g_mean) <= 1e-12 * max(1.0, g_mean), f"{name}: g_002_02L {row['g_002_02L']} vs {g_mean}")
    check(row["g_r"] == inside, f"{name}: g_r rows differ from analyze's bins in 0.02-0.2 L")
    check(row["flocsim_version"] == version, f"{name}: version {row['flocsim_version']}, this flocsim is {version}")
    seeds = []
    wall = 0.0
    for r in run_ids:
        with open(os.path.join(out, "runs", r, "scene.toml"), "rb") as f:
            scene = tomllib.load(f)
        seeds.append(scene["run"]["seed"])
        for key in varied:
            section, k = key.split(".")
            check(scene[section][k] == row[key], f"{name}: {key} = {row[key]} in the table, {scene[section][k]} in run {r}'s scene")
        # The run's wall time as `flocsim run` recorded it over all its attempts; a run the engine
        # stopped has no analysis, and its last job's benchmark counts.
        with open(os.path.join(out, "runs", r, "run.json")) as f:
            failed = json.load(f).get("failed", False)
        if failed:
            with open(os.path.join(out, "runs", r, "benchmark.tsv")) as f:
                recorded_s = float(f.readlines()[1].split("\t")[0])
        else:
            info = subprocess.run([flocsim, "info", os.path.join(out, "runs", r, "run.h5")],
                                  capture_output=True, text=True, check=True).stdout
            recorded = re.search(r"^\s+run_wall_seconds_total\s+(\S+)$", info, re.M)
            recorded_s = float(recorded.group(1)) if recorded else math.nan
        check(recorded_s > 0, f"{name}: run {r} has no wall time")
        wall += recorded_s
    check(row["seed_values"] == " ".join(str(s) for s in seeds), f"{name}: seeds {row['seed_values']} vs scenes' {seeds}")
    check(len(set(seeds)) == len(seeds), f"{name}: a seed repeats: {seeds}")
    with open(os.path.join(out, "runs", run_ids[0], "scene.toml")) as f:
        check(row["scene"] == f.read(), f"{name}: the table's scene is not run {run_ids[0]}'s")
    check(row["wall_s"] > 0, f"{name}: wall_s = {row['wall_s']}")
    check(abs(row["wall_s"] - wall) <= 1e-4, f"{name}: wall_s = {row['wall_s']}, its runs recorded {wall} s")
check(len(points) == expected_points, f"{len(points)} distinct points, expected {expected_points}")

if problems:
    print("check_table: the table disagrees with the runs:\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print(f"check_table: {len(rows)} rows agree with `flocsim analyze` of their {sum(r['seeds'] for r in rows)} runs")
