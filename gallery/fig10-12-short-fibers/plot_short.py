#!/usr/bin/python3
"""The paper's Figs. 10-12 from the sweep sweeps/fig10_12_short.toml: short fibers (r_p 35,
mu_stat 20), rigid, flexible straight and U-shaped, with and without weak attraction.

  /usr/bin/python3 gallery/fig10-12-short-fibers/plot_short.py runs/fig10_12_short \\
      --floc gallery/fig3/fig3a.json --out gallery/fig10-12-short-fibers

Writes g_r.png (Fig. 10: g(r) at the largest nL^3 beside the Fig. 3(a) floc), eta_sp.png (Fig.
11), pp_xz.png (Fig. 12) and summary.json (every point, then the claims).

Errors. Per run, the mean of eta_sp and <pp>_xz over the window's frames and its standard error
by blocking (frames of a sheared suspension are correlated); per point the mean of its runs, with
the larger of two errors: the runs' own errors combined, and the spread between the runs (two
seeds give that spread one degree of freedom only, so the within-run error guards it from being
small by chance). A difference is significant when it exceeds twice its combined error.
"""
import argparse
import json
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# The autocorrelation-corrected error of bench/compare_engines.py, the acceptance's own.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
from compare_engines import blocking_error  # noqa: E402

KINDS = [  # (name, N_seg, theta_eq), the sweep's [[zip]] in order
    ("rigid", 1, 0.0),
    ("flexible straight", 5, 0.0),
    ("U-shaped", 5, 0.1),
]


def window_series(path, from_strain):
    """eta_sp (sigma_p,xz) and <pp>_xz per frame of the averaging window of one trajectory."""
    with h5py.File(path, "r") as f:
        obs = f["observables"]
        t = np.asarray(obs["stress/time"])
        sel = t >= from_strain - 1e-9
        eta = np.asarray(obs["stress/value"])[sel, 0, 2]
        pp = np.asarray(obs["orientation_tensor/value"])[sel, 0, 2]
    return eta, pp


def point_mean(values, errors):
    """Mean of a point's runs and its error (module docstring)."""
    values, errors = np.asarray(values), np.asarray(errors)
    mean = float(np.mean(values))
    within = float(math.sqrt(np.sum(errors**2)) / len(values))
    spread = float(np.std(values, ddof=1) / math.sqrt(len(values))) if len(values) > 1 else 0.0
    return mean, max(within, spread)


def load_points(sweep_dir):
    with open(os.path.join(sweep_dir, "plan.json")) as f:
        plan = json.load(f)
    # The table's wall time per point (`flocsim sweep collect`: its runs' Snakemake benchmarks).
    with open(os.path.join(sweep_dir, "sweep.json")) as f:
        rows = json.load(f)["rows"]
    wall_of_point = {row["point"]: row["wall_s"] for row in rows}
    # A point run again with a later engine keeps the table's record of which engine made it.
    version_of_point = {row["point"]: row["flocsim_version"] for row in rows}
    points = []
    for p in plan["points"]:
        v = {k: float(x) for k, x in p["values"].items()}
        kind = next(name for name, seg, theta in KINDS
                    if seg == int(v["fiber.segments"]) and abs(theta - v["fiber.theta_eq"]) < 1e-12)
        analysis_path = os.path.join(sweep_dir, "points", p["id"] + ".json")
        if not os.path.exists(analysis_path):
            raise SystemExit(f"{analysis_path}: missing; finish the sweep first "
                             f"(flocsim sweep run sweeps/fig10_12_short.toml -o {sweep_dir})")
        with open(analysis_path) as f:
            analysis = json.load(f)
        runs = analysis.get("runs", [analysis])
        from_strain = runs[0]["from_strain"]
        eta, eta_err, pp, pp_err = [], [], [], []
        failed = {f["run"]: f for f in analysis.get("runs_failed", [])}
        for r in p["runs"]:
            run_dir = os.path.join(sweep_dir, "runs", r["id"])
            if r["id"] in failed:  # stopped by the engine: not in the point's statistics
                continue
            e, q = window_series(os.path.join(run_dir, "run.h5"), from_strain)
            eta.append(float(np.mean(e)))
            eta_err.append(blocking_error(e))
            pp.append(float(np.mean(q)))
            pp_err.append(blocking_error(q))
        eta_mean, eta_error = point_mean(eta, eta_err)
        pp_mean, pp_error = point_mean(pp, pp_err)
        points.append({
            "kind": kind, "attraction": v["contact.attraction"],
            "concentration": v["suspension.concentration"],
            "seeds": [r["seed"] for r in p["runs"] if r["id"] not in failed],
            "runs_failed": list(failed.values()), "fibers": runs[0]["fibers"],
            "window": [from_strain, runs[0]["to_strain"]],
            "g_001L": analysis["g_001L"], "g_001L_error": analysis.get("g_001L_error"),
            "flocculated": analysis["flocculated"],
            "g_002_02L": analysis["g_band"]["mean"], "g_002_02L_error": analysis["g_band"]["error"],
            "n_c": analysis["n_c"], "n_c_fiber_pairs": analysis["n_c_fibers"]["mean"],
            "largest_floc_share": float(np.mean([r["largest_floc_share"] for r in runs])),
            "eta_sp": eta_mean, "eta_sp_error": eta_error, "eta_sp_runs": eta,
            "pp_xz": pp_mean, "pp_xz_error": pp_error, "pp_xz_runs": pp,
            "g_r": analysis["g_r"], "wall_s": wall_of_point[p["id"]],
            "flocsim_version": version_of_point[p["id"]],
        })
    return plan, points


def find(points, kind, attraction, concentration):
    for p in points:
        if p["kind"] == kind and p["attraction"] == attraction and p["concentration"] == concentration:
            return p
    raise KeyError((kind, attraction, concentration))


def difference(a, b, key):
    """b - a for quantity key, its combined error and z."""
    d = b[key] - a[key]
    e = math.hypot(a[key + "_error"], b[key + "_error"])
    return d, e, d / e if e > 0 else math.inf


def plot_curves(points, concentrations, key, ylabel, title, path):
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    colours = {"rigid": "#1f77b4", "flexible straight": "#d62728", "U-shaped": "#2ca02c"}
    for kind, _, _ in KINDS:
        for attraction, style, marker in ((0.0, "-", "o"), (9.0, "--", "s")):
            ps = [find(points, kind, attraction, c) for c in concentrations]
            ax.errorbar(concentrations, [p[key] for p in ps], yerr=[p[key + "_error"] for p in ps],
                        color=colours[kind], ls=style, marker=marker, capsize=3,
                        mfc="white" if attraction == 0 else colours[kind],
                        label=f"{kind}, $A_N$ = {attraction:g}")
    ax.set_xlabel("$nL^3$")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7.5)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweep", help="the sweep directory of sweeps/fig10_12_short.toml")
    ap.add_argument("--floc", help="analysis JSON of a flocculated run (Fig. 4(a), curve a)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    plan, points = load_points(args.sweep)
    concentrations = sorted({p["concentration"] for p in points})
    top = concentrations[-1]

    # Fig. 10: g(r) at the largest concentration, and the Fig. 3(a) floc.
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for p in [q for q in points if q["concentration"] == top]:
        r = [b[0] for b in p["g_r"] if b[1] is not None]
        g = [b[1] for b in p["g_r"] if b[1] is not None]
        ax.plot(r, g, ls="-" if p["attraction"] == 0 else "--", marker=".",
                label=f"{p['kind']}, $A_N$ = {p['attraction']:g}")
    if args.floc:
        with open(args.floc) as f:
            floc = json.load(f)
        ax.plot([b[0] for b in floc["g_r"]], [b[1] for b in floc["g_r"]], color="k", lw=2,
                label="Fig. 3(a) floc ($r_p$ 75, $nL^3$ 20)")
    ax.axhline(3.0, color="grey", lw=0.8, ls=":")
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.set_xlim(0, 0.5)
    ax.set_xlabel("r / L (fiber centres)")
    ax.set_ylabel("g(r)")
    ax.set_title(f"Fig. 10: $r_p$ = 35, $\\mu^{{stat}}$ = 20, $nL^3$ = {top:g}", fontsize=10)
    ax.legend(fontsize=7.5)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "g_r.png"), dpi=130)
    plt.close(fig)
    plot_curves(points, concentrations, "eta_sp", "$\\eta_{sp}$",
                "Fig. 11: specific viscosity, $r_p$ = 35, $\\mu^{stat}$ = 20",
                os.path.join(args.out, "eta_sp.png"))
    plot_curves(points, concentrations, "pp_xz", "$\\langle pp \\rangle_{xz}$",
                "Fig. 12: orientation of the segments, $r_p$ = 35, $\\mu^{stat}$ = 20",
                os.path.join(args.out, "pp_xz.png"))

    def rise(kind, key, c):
        return difference(find(points, kind, 0.0, c), find(points, kind, 9.0, c), key)

    def describe(kind, key):
        parts = []
        for c in concentrations:
            d, e, z = rise(kind, key, c)
            parts.append(f"{d:+.3g} ± {e:.2g} (z {z:+.1f}) at nL^3 {c:g}")
        return "; ".join(parts)

    flocculated = [p for p in points if p["flocculated"]]
    worst = max(points, key=lambda p: p["g_001L"])
    claims = [{
        "claim": "Short fibers (r_p 35), rigid, flexible straight or U-shaped, with or without "
                 "attraction, stay homogeneous at nL^3 17-52.4 (Fig. 10)",
        "paper": "In each case (as well as at smaller concentrations), the structures remain homogeneous",
        "flocsim": f"{len(flocculated)} of {len(points)} points flocculated (g(0.01L) >= 3); the "
                   f"largest g(0.01L) is {worst['g_001L']:.2f} ({worst['kind']}, A_N "
                   f"{worst['attraction']:g}, nL^3 {worst['concentration']:g}); g over 0.02-0.2 L "
                   f"{min(p['g_002_02L'] for p in points):.2f}-{max(p['g_002_02L'] for p in points):.2f}",
        "agrees": not flocculated,
    }]
    # Fig. 11: attraction raises eta_sp, more for flexible than for rigid fibers.
    straight_rises = [rise(k, "eta_sp", c) for k in ("rigid", "flexible straight") for c in concentrations]
    claims.append({
        "claim": "Weak attraction raises the specific viscosity of straight fibers (Fig. 11)",
        "paper": "The addition of attractive forces causes a significant increase in the specific viscosity",
        "flocsim": f"eta_sp(A_N 9) - eta_sp(A_N 0): rigid {describe('rigid', 'eta_sp')}; flexible "
                   f"straight {describe('flexible straight', 'eta_sp')}",
        "agrees": all(d > 0 for d, _, _ in straight_rises) and
                  sum(z > 2 for _, _, z in straight_rises) >= len(straight_rises) // 2 + 1,
    })
    relative = {}
    for kind in ("rigid", "flexible straight"):
        relative[kind] = [find(points, kind, 9.0, c)["eta_sp"] / find(points, kind, 0.0, c)["eta_sp"] - 1
                          for c in concentrations]
    claims.append({
        "claim": "Attraction raises eta_sp more for flexible than for rigid straight fibers (Fig. 11)",
        "paper": "The influence of attractive forces on the specific viscosity is more significant for "
                 "flexible fibers than for straight, rigid fibers",
        "flocsim": "relative rise " + "; ".join(
            f"nL^3 {c:g}: flexible {relative['flexible straight'][i]:+.0%}, rigid {relative['rigid'][i]:+.0%}"
            for i, c in enumerate(concentrations)),
        "agrees": all(f > r for f, r in zip(relative["flexible straight"], relative["rigid"])),
    })
    curved = [rise("U-shaped", "eta_sp", c) for c in concentrations]
    above = [find(points, "U-shaped", a, c)["eta_sp"] > find(points, "flexible straight", a, c)["eta_sp"]
             for a in (0.0, 9.0) for c in concentrations]
    claims.append({
        "claim": "Attraction leaves the viscosity of U-shaped fibers unchanged, and it stays above "
                 "that of straight flexible fibers (Fig. 11)",
        "paper": "The specific viscosity of the curved fiber suspensions is not altered significantly, "
                 "but remains larger than the viscosity of straight fiber suspensions",
        "flocsim": f"eta_sp(A_N 9) - eta_sp(A_N 0) for U-shaped fibers: {describe('U-shaped', 'eta_sp')}; "
                   f"U-shaped above flexible straight at {sum(above)} of {len(above)} (A_N, nL^3) pairs",
        "agrees": all(abs(z) <= 2 for _, _, z in curved) and all(above),
    })
    pp_straight = [rise(k, "pp_xz", c) for k in ("rigid", "flexible straight") for c in concentrations]
    pp_curved = [rise("U-shaped", "pp_xz", c) for c in concentrations]
    claims.append({
        "claim": "Attraction turns the segments of straight fibers away from the flow (larger "
                 "<pp>_xz) and leaves curved fibers' orientation unchanged (Fig. 12)",
        "paper": "The addition of attractive forces causes segments of straight fibers to spend more "
                 "time oriented away from the direction of flow ... The orientation of the curved fiber "
                 "suspensions is not altered significantly by attractive forces",
        "flocsim": f"<pp>_xz(A_N 9) - <pp>_xz(A_N 0): rigid {describe('rigid', 'pp_xz')}; flexible "
                   f"straight {describe('flexible straight', 'pp_xz')}; U-shaped {describe('U-shaped', 'pp_xz')}",
        "agrees": all(d > 0 for d, _, _ in pp_straight) and
                  sum(z > 2 for _, _, z in pp_straight) >= len(pp_straight) // 2 + 1 and
                  all(abs(z) <= 2 for _, _, z in pp_curved),
    })
    summary = {
        "study": "Figs. 10-12: short fibers with and without weak attraction",
        "sweep": plan["sweep_file"],
        "flocsim_versions": sorted({p["flocsim_version"] for p in points}),
        "parameters": {"r_p": 35, "mu_stat": 20, "mu_kin": 0, "box_L": 1.5, "S_eff": 0.7,
                       "A_N": [0, 9], "repulsion_F": 150, "decay_a": 20, "attraction_decay_aA": 35},
        "wall_s": sum(p["wall_s"] for p in points),
        "points": [{k: v for k, v in p.items() if k != "g_r"} for p in points],
        "claims": claims,
    }
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")
    for c in claims:
        print(f"{'agrees' if c['agrees'] else 'DISAGREES'}: {c['claim']}\n    {c['flocsim']}")
    print(f"{len(points)} points, {sum(len(p['seeds']) for p in points)} runs, "
          f"{summary['wall_s'] / 3600:.2f} core-hours")
    return 0


if __name__ == "__main__":
    sys.exit(main())
