#!/usr/bin/python3
"""The paper's Sec. 3.2 from two sweeps: g(0.01L), g over 0.02-0.2 L and <n_c> of the Fig. 3(a)
fibers, (N_seg, r_p, nL^3, S_eff, theta_eq, phi_eq) = (5, 75, 20, 0.05, 0.8, 0.7), against mu_stat
(sweeps/mu_range.toml), and mu_min by bisection on mu_stat (sweeps/mu_min.toml).

  /usr/bin/python3 gallery/mu-range/plot_mu_range.py runs/mu_range --mu-min runs/mu_min \\
      --out gallery/mu-range

Writes mu_range.png (g(0.01L), g over 0.02-0.2 L and <n_c> against mu_stat with their errors;
mu_min's bracket shaded; the paper's mu_min ~ 5 and mu_max ~ 10 marked) and summary.json (every
point, mu_min's bracket, then the claims). Without --mu-min, or while its bisection is open, the
mu_min claim is left undecided. An interim table (`flocsim sweep collect DIR --partial`) is
drawn as far as it goes; claims whose points are missing are left undecided.

Errors as gallery/sweep_table.py takes them (g as `flocsim analyze` pools it over a point's
runs; <n_c> the larger of the runs' blocking errors combined and their spread).

The claims' rules, fixed before the runs were made:
- "homogeneous at mu_stat 0": the pooled g(0.01L) < 3.
- "mu_min ~ 5": the bisection's bracket (low, high] meets [5/1.5, 5 x 1.5].
- "heterogeneity increases above mu_min": g over 0.02-0.2 L higher at mu_stat 10 than at 5 by
  more than twice the combined error.
- "no appreciable change from mu_max ~ 10": g(0.01L) and <n_c> at mu_stat 20 and 40 each within
  twice the combined error of mu_stat 10's.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import sweep_table  # noqa: E402

MU_MIN_PAPER, MU_MAX_PAPER = 5.0, 10.0
PAPER = {
    "zero": "For mu_stat = 0, the suspension structure remains homogeneous regardless of the other "
            "parameter values",
    "mu_min": "For the parameter values (5, 75, 20, 0.05, 0.8, 0.7), mu_min ~ 5",
    "rises": "As mu_stat is increased further, the degree of heterogeneity increases",
    "mu_max": "for mu_stat >= mu_max the structure as characterized by g(r = 0.01L) or "
              "<n_c(gamma -> inf)> no longer changes appreciably ... mu_max ~ 10",
}
undecided = sweep_table.undecided
z_of = sweep_table.z_of


def find(points, mu):
    return next((p for p in points if p["mu_stat"] == mu and p["seeds"]), None)


def stats(p):
    return sweep_table.point_stats(p, f"mu_stat {p['mu_stat']:g}")


def claim_zero(points):
    claim = "Without friction (mu_stat 0) the suspension stays homogeneous (Sec. 3.2)"
    p = find(points, 0.0)
    if p is None:
        return undecided(claim, PAPER["zero"], "no finished runs at mu_stat 0")
    return {"claim": claim, "paper": PAPER["zero"], "flocsim": stats(p), "agrees": not p["flocculated"]}


def claim_mu_min(search):
    return sweep_table.bisection_claim(
        f"mu_min of the Fig. 3(a) fibers is ~ {MU_MIN_PAPER:g} (Sec. 3.2)", PAPER["mu_min"], search,
        MU_MIN_PAPER)


def claim_rises(points):
    claim = "Heterogeneity rises with mu_stat above mu_min: g(0.02-0.2 L) higher at 10 than at 5 (Sec. 3.2)"
    a, b = find(points, 5.0), find(points, 10.0)
    if a is None or b is None:
        return undecided(claim, PAPER["rises"], "mu_stat 5 or 10 has no finished runs")
    z = z_of(a, b, "g_002_02L")
    return {"claim": claim, "paper": PAPER["rises"],
            "flocsim": f"{stats(a)}; {stats(b)}; difference of g(0.02-0.2 L) z {z:+.1f}",
            "agrees": bool(z > 2)}


def claim_mu_max(points):
    claim = (f"From mu_max ~ {MU_MAX_PAPER:g} on, g(0.01L) and <n_c> no longer change: mu_stat 20 and "
             "40 as 10 (Sec. 3.2)")
    ref = find(points, MU_MAX_PAPER)
    above = [find(points, mu) for mu in (20.0, 40.0)]
    if ref is None or any(p is None for p in above):
        return undecided(claim, PAPER["mu_max"], "mu_stat 10, 20 or 40 has no finished runs")
    parts, agrees = [stats(ref)], True
    for p in above:
        z_g, z_n = z_of(ref, p, "g_001L"), z_of(ref, p, "n_c")
        parts.append(f"{stats(p)} (against 10: g(0.01L) z {z_g:+.1f}, <n_c> z {z_n:+.1f})")
        agrees = agrees and abs(z_g) <= 2 and abs(z_n) <= 2
    return {"claim": claim, "paper": PAPER["mu_max"], "flocsim": "; ".join(parts), "agrees": bool(agrees)}


def plot(points, search, path):
    fig, axes = plt.subplots(3, 1, figsize=(5.6, 7.6), sharex=True)
    shown = [p for p in points if p["seeds"]]
    x = [p["mu_stat"] for p in shown]
    for ax, key, ylabel in ((axes[0], "g_001L", "g(0.01L)"), (axes[1], "g_002_02L", "g over 0.02-0.2 L"),
                            (axes[2], "n_c", "<n_c> (segment pairs)")):
        ax.errorbar(x, [p[key] for p in shown], yerr=[p[key + "_error"] or 0.0 for p in shown],
                    fmt="o-", color="k", capsize=3)
        for p in shown:
            if p["flocculated"]:
                ax.plot([p["mu_stat"]], [p[key]], "o", color="k")
            else:
                ax.plot([p["mu_stat"]], [p[key]], "o", mfc="white", mec="k")
        if search and search.get("found"):
            ax.axvspan(search["low"], search["high"], color="tab:blue", alpha=0.2, lw=0)
        ax.axvline(MU_MIN_PAPER, color="tab:blue", ls=":", lw=1)
        ax.axvline(MU_MAX_PAPER, color="tab:red", ls=":", lw=1)
        ax.set_ylabel(ylabel)
    axes[0].axhline(3.0, color="grey", lw=0.8, ls="--")
    axes[0].set_title("Sec. 3.2, Fig. 3(a) fibers: filled = flocculated; shaded = mu_min bracket;\n"
                      "dotted: the paper's mu_min ~ 5 (blue) and mu_max ~ 10 (red)", fontsize=8)
    axes[2].set_xlabel("mu_stat")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir", help="the sweep of sweeps/mu_range.toml")
    ap.add_argument("--mu-min", help="the sweep of sweeps/mu_min.toml (its search.json)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    sweep, points = sweep_table.study_points(a.sweep_dir, "sweeps/mu_range.toml", ["contact.mu_stat"])
    for p in points:
        p["mu_stat"] = p.pop("contact.mu_stat")
    points.sort(key=lambda p: p["mu_stat"])
    search = sweep_table.load_search(a.mu_min)
    plot(points, search, os.path.join(a.out, "mu_range.png"))
    claims = [claim_zero(points), claim_mu_min(search), claim_rises(points), claim_mu_max(points)]
    sweep_table.write_summary(
        a.out, "mu-range", "Sec. 3.2: structure against mu_stat, mu_min and mu_max", sweep, points,
        {"N_seg": 5, "r_p": 75, "nL3": 20, "S_eff": 0.05, "theta_eq": 0.8, "phi_eq": 0.7, "mu_kin": 0,
         "box_L": 2, "strain": 1500}, claims,
        mu_min=None if search is None else {k: search.get(k) for k in ("found", "low", "high", "width")})
    return 0


if __name__ == "__main__":
    sys.exit(main())
