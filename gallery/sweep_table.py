"""Points of a finished sweep (`flocsim sweep run ... -o DIR`) for the gallery's study plots: each
row of DIR/sweep.json with the scene values it was run with and, per point, <n_c> over the
analysis window with an error from its runs.

Errors of <n_c>. Per run, the mean of contacts_per_fiber over the window (`analysis.from_strain`,
else the last third of the strain reached, as `flocsim analyze` takes it) and its standard error
by blocking (bench/compare_engines.py); per point the mean of its runs with the larger of two
errors: the runs' own errors combined, and the spread between the runs (two seeds give that
spread one degree of freedom only, so the within-run error guards it from being small by chance).
"""
import json
import math
import os
import sys
import tomllib

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench"))
from compare_engines import blocking_error  # noqa: E402


def point_mean(values, errors):
    """Mean of a point's runs and its error (module docstring)."""
    values, errors = np.asarray(values, dtype=float), np.asarray(errors, dtype=float)
    mean = float(np.mean(values))
    within = float(math.sqrt(np.sum(errors**2)) / len(values))
    spread = float(np.std(values, ddof=1) / math.sqrt(len(values))) if len(values) > 1 else 0.0
    return mean, max(within, spread)


def run_n_c(path, from_strain):
    """<n_c> of one trajectory over its analysis window, with its blocking error."""
    with h5py.File(path, "r") as f:
        t = np.asarray(f["observables/contacts_per_fiber/time"])
        n_c = np.asarray(f["observables/contacts_per_fiber/value"])
    start = from_strain if from_strain is not None else t[-1] - (t[-1] - t[0]) / 3.0
    sel = t >= start - 1e-9
    values = n_c[sel]
    error = blocking_error(values) if len(values) >= 2 else 0.0
    return float(np.mean(values)), 0.0 if math.isnan(error) else error


def load(sweep_dir, sweep_file):
    """The rows of DIR/sweep.json, each with its resolved scene ("scene_values": the scene's
    tables) and <n_c> ("n_c", "n_c_error") from its runs' trajectories."""
    table = os.path.join(sweep_dir, "sweep.json")
    if not os.path.exists(table):
        raise SystemExit(f"{table}: missing; run the sweep first "
                         f"(flocsim sweep run {sweep_file} -o {sweep_dir})")
    with open(table) as f:
        sweep = json.load(f)
    rows = []
    for row in sweep["rows"]:
        scene = tomllib.loads(row["scene"])
        from_strain = scene.get("analysis", {}).get("from_strain")
        per_run = []
        for run_id in row["runs"].split():
            path = os.path.join(sweep_dir, "runs", run_id, "run.h5")
            per_run.append(run_n_c(path, from_strain))
        if per_run:
            row["n_c"], row["n_c_error"] = point_mean([v for v, _ in per_run], [e for _, e in per_run])
        row["scene_values"] = scene
        rows.append(row)
    return sweep, rows


def segment_half_length(scene):
    """l = r_p / N_seg [b] (DESIGN: L = 2 l N_seg = 2 r_p b)."""
    return float(scene["fiber"]["aspect_ratio"]) / int(scene["fiber"]["segments"])


def curvature(scene):
    """b/R_U of Eq. 9 with lengths in b: (2/l) tan(|theta_eq|/4)."""
    return 2.0 / segment_half_length(scene) * math.tan(abs(float(scene["fiber"]["theta_eq"])) / 4.0)


def crowding_factor(nL3):
    """N = (2/3) C_v r_p^2 with C_v = (pi/4) d^2 L n: (pi/6) nL^3 for straight cylinders."""
    return math.pi / 6.0 * nL3


def add_crowding_axis(ax):
    """A right-hand axis of the crowding factor over an axis of nL^3 (call once its limits are set)."""
    lo, hi = ax.get_ylim()
    right = ax.twinx()
    right.set_ylim(crowding_factor(lo), crowding_factor(hi))
    right.set_ylabel("crowding factor N = (2/3) C$_v$ r$_p^2$")


def print_claims(study, claims):
    for c in claims:
        verdict = "agrees" if c["agrees"] else "undecided" if c["agrees"] is None else "DISAGREES"
        print(f"{study}: {verdict}: {c['claim']}: {c['flocsim']}")
