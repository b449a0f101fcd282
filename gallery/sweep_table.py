"""Points of a finished sweep (`flocsim sweep run ... -o DIR`) for the gallery's study plots: each
row of DIR/sweep.json with the scene values it was run with and, per point, <n_c> over the
analysis window with an error from its runs.

Runs the engine stopped (run.json "failed") are left out, as the point's analysis leaves them.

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
    tables), the runs pooled ("runs_kept") and those the engine stopped ("runs_failed", with
    their reasons, from the point's analysis: left out of its statistics), and <n_c> ("n_c",
    "n_c_error") from the kept runs' trajectories (None where every run stopped)."""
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
        with open(os.path.join(sweep_dir, "points", row["point"] + ".json")) as f:
            row["runs_failed"] = json.load(f).get("runs_failed", [])
        failed = {f["run"] for f in row["runs_failed"]}
        row["runs_kept"] = [run for run in row["runs"].split() if run not in failed]
        per_run = [run_n_c(os.path.join(sweep_dir, "runs", run, "run.h5"), from_strain)
                   for run in row["runs_kept"]]
        row["n_c"], row["n_c_error"] = (point_mean([v for v, _ in per_run], [e for _, e in per_run])
                                        if per_run else (None, None))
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


def scene_value(value):
    """A varied value of the table as a number (a float, inf included) or a string: the table
    keeps what JSON cannot hold as its TOML text ('pin', inf)."""
    if isinstance(value, str):
        try:
            value = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            return value
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else value


def study_points(sweep_dir, sweep_file, keys):
    """Per row of DIR/sweep.json (load): the values of `keys` (scene_value) and the point's
    statistics, over the runs the engine did not stop."""
    sweep, rows = load(sweep_dir, sweep_file)
    points = []
    for r in rows:
        p = {"point": r["point"]}
        for k in keys:
            p[k] = scene_value(r.get(k))  # None: not varied in this table
        p.update({
            "seeds": r["seeds"], "runs": r["runs_kept"], "runs_failed": r["runs_failed"],
            "g_001L": r["g_001L"], "g_001L_error": r["g_001L_error"], "flocculated": r["flocculated"],
            "g_002_02L": r["g_002_02L"], "g_002_02L_error": r["g_002_02L_error"],
            "S_k_min": r["S_k_min"], "n_c": r["n_c"], "n_c_error": r["n_c_error"],
            "n_c_fiber_pairs": r["n_c_fiber_pairs"], "eta_sp": r["eta_sp"], "flocs": r["flocs"],
            "g_r": r["g_r"], "wall_s": r["wall_s"], "flocsim_version": r["flocsim_version"],
        })
        points.append(p)
    return sweep, points


def z_of(a, b, key):
    """(b - a) / the combined error of quantity key of two points."""
    e = math.hypot(a.get(key + "_error") or 0.0, b.get(key + "_error") or 0.0)
    d = b[key] - a[key]
    return d / e if e > 0 else (0.0 if d == 0 else math.copysign(math.inf, d))


def point_stats(p, label):
    """One point's statistics in words, for a claim's "flocsim" text."""
    g_error = f" +- {p['g_001L_error']:.2f}" if p.get("g_001L_error") is not None else ""
    return (f"{label}: g(0.01L) {p['g_001L']:.2f}{g_error}, g(0.02-0.2 L) {p['g_002_02L']:.3f} +- "
            f"{p['g_002_02L_error']:.3f}, <n_c> {p['n_c']:.2f} +- {p['n_c_error']:.2f}, {p['seeds']} run(s)")


def stopped_runs(p):
    """Text for the runs of a point the engine stopped, or nothing."""
    if not p or not p.get("runs_failed"):
        return ""
    return " (stopped by the engine: " + "; ".join(
        f"run {f['run']} at strain {f.get('strain_reached')}: {f.get('reason')}" for f in p["runs_failed"]) + ")"


def undecided(claim, paper, why):
    return {"claim": claim, "paper": paper, "flocsim": why, "agrees": None}


def bisection_claim(claim, paper, search, expected, factor=1.5):
    """A threshold found by a sweep's [search] (one bisection's search.json, or None) against the
    paper's value `expected`: agrees where the bracket (low, high] meets [expected / factor,
    expected x factor]; disagrees where both ends of the search gave one verdict (no threshold
    inside); undecided while the bisection is open or was not run."""
    if search is None:
        return undecided(claim, paper, "the bisection has not been run")
    if not search.get("found"):
        ends = sorted(search["rounds"][0], key=lambda r: r["value"]) if search.get("rounds") else []
        if len(ends) == 2 and ends[0]["flocculated"] == ends[1]["flocculated"] and search.get("done", True):
            word = "flocculated" if ends[0]["flocculated"] else "homogeneous"
            return {"claim": claim, "paper": paper,
                    "flocsim": f"{word} at both ends of the search, {ends[0]['value']:g} and "
                               f"{ends[1]['value']:g}: no threshold inside", "agrees": False}
        return undecided(claim, paper, f"the bisection is open: bracket ({search['low']:g}, "
                         f"{search['high']:g}] so far")
    low, high = float(search["low"]), float(search["high"])
    return {"claim": claim, "paper": paper,
            "flocsim": f"threshold in ({low:g}, {high:g}] (homogeneous at {low:g}, flocculated at {high:g})",
            "agrees": bool(low < expected * factor and high > expected / factor)}


def load_search(sweep_dir):
    """DIR/search.json, or None where the directory or the file does not exist."""
    if not sweep_dir:
        return None
    path = os.path.join(sweep_dir, "search.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def plot_g_r(points, path, title, label, dashed=lambda p: False):
    """g(r) of the fiber centres of every point with finished runs, one line each over the table's
    bins (0.02-0.2 L), with the verdict's own bin, g(0.01L), as an open circle of the same colour
    with its error, and the floc threshold g(0.01L) = 3 marked (the caller has chosen
    matplotlib's backend)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.4))
    for p in points:
        if not p["seeds"] or not p["g_r"]:
            continue
        r = [b[0] for b in p["g_r"] if b[1] is not None]
        g = [b[1] for b in p["g_r"] if b[1] is not None]
        (line,) = ax.plot(r, g, marker=".", ls="--" if dashed(p) else "-",
                          label=f"{label(p)}, {p['seeds']} run(s)")
        if p.get("g_001L") is not None:
            ax.errorbar([0.01], [p["g_001L"]], yerr=[p.get("g_001L_error") or 0.0], marker="o",
                        mfc="none", color=line.get_color(), ls="none", capsize=2)
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.plot([0.01], [3.0], marker="_", ms=14, color="k", ls="none", label="floc threshold g(0.01L) = 3")
    ax.set_xlim(0, 0.5)
    ax.set_xlabel("r / L (fiber centres)")
    ax.set_ylabel("g(r)")
    ax.set_title(title, fontsize=8.5)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def json_safe(value):
    """inf as the string "inf" (JSON has no infinity), everything else as it is."""
    return "inf" if isinstance(value, float) and math.isinf(value) else value


def write_summary(out_dir, name, study, sweep, points, parameters, claims, **extra):
    """OUT/summary.json of a study: its sweep, engine versions, parameters, wall time, every point
    (without its g(r) bins), `extra`, the points not analysed yet, then the claims; and the claims
    printed."""
    summary = {
        "study": study,
        "sweep": sweep.get("sweep_file"),
        "flocsim_versions": sorted({p["flocsim_version"] for p in points}),
        "parameters": parameters,
        "wall_s": sum(p["wall_s"] or 0.0 for p in points),
        "points": [{k: json_safe(v) for k, v in p.items() if k != "g_r"} for p in points],
        **extra,
        "missing_points": sweep.get("missing_points", []),
        "claims": claims,
    }
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")
    print_claims(name, claims)
    if summary["missing_points"]:
        print(f"{name}: interim: {len(summary['missing_points'])} points not analysed yet are left out")
    return summary
