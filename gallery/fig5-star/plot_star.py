#!/usr/bin/python3
"""Fig. 5 of the paper from a flocsim star sweep (sweeps/fig5_star.toml).

  /usr/bin/python3 gallery/fig5-star/plot_star.py SWEEP_DIR [--frames DIR] [--out DIR]

reads SWEEP_DIR/search.json (one bisection on mu_stat per S_eff), plan.json and the point
analyses, and writes OUT/mu_crit.png (mu_crit against S_eff, each bracket as an error bar),
OUT/star_sheet.png (from --frames DIR/{intact,dispersed}/frame_*.png, when given) and
OUT/summary.json (brackets, runs, claims).
"""
import argparse
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The friction coefficient of cellulose fibers the paper compares with (Sec. 3.2).
MU_CELLULOSE = 0.5


def load(path):
    with open(path) as f:
        return json.load(f)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir")
    parser.add_argument("--frames", help="folder with intact/ and dispersed/ frame PNGs")
    parser.add_argument("--out", default="gallery/fig5-star")
    a = parser.parse_args()
    d = a.sweep_dir
    search = load(os.path.join(d, "search.json"))
    plan = load(os.path.join(d, "plan.json"))
    table = load(os.path.join(d, "sweep.json"))
    run_of_point = {p["id"]: p["runs"][0]["id"] for p in plan["points"]}
    wall_of_point = {r["point"]: r["wall_s"] for r in table["rows"]}

    rows = []
    for one in search["searches"]:
        s_eff = one["values"]["fiber.stiffness"]
        runs = []
        for rnd in one["rounds"]:
            for r in rnd:
                p = load(os.path.join(d, "points", r["point"] + ".json"))
                runs.append({"mu_stat": r["value"], "intact": r["single_floc"], "point": r["point"],
                             "run": run_of_point[r["point"]],
                             "largest_cluster": max(p["flocs"]) if p["flocs"] else 1,
                             "spread_first_L": p["largest_center_distance_first"],
                             "spread_last_L": p["largest_center_distance_last"],
                             "wall_s": wall_of_point.get(r["point"])})
        runs.sort(key=lambda r: r["mu_stat"])
        rows.append({"S_eff": s_eff, "found": one["found"], "mu_crit_low": one.get("low"),
                     "mu_crit_high": one.get("high"), "runs": runs})
    rows.sort(key=lambda r: r["S_eff"])
    found = [r for r in rows if r["found"]]
    if not found:
        print("plot_star: no bisection found a threshold", file=sys.stderr)
        return 1

    # mu_crit against S_eff on log axes: each bracket as a bar, its geometric middle as the marker;
    # a bracket that starts at 0 is an upper bound (a downward arrow at its upper end).
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    closed = [r for r in found if r["mu_crit_low"] > 0]
    bounds = [r for r in found if r["mu_crit_low"] <= 0]
    x = [r["S_eff"] for r in closed]
    mid = [(r["mu_crit_low"] * r["mu_crit_high"]) ** 0.5 for r in closed]
    yerr = [[m - r["mu_crit_low"] for m, r in zip(mid, closed)],
            [r["mu_crit_high"] - m for m, r in zip(mid, closed)]]
    ax.errorbar(x, mid, yerr=yerr, fmt="o-", color="k", capsize=3,
                label="flocsim: mu_crit (bisection bracket)")
    for r in bounds:
        ax.errorbar([r["S_eff"]], [r["mu_crit_high"]], yerr=[[0.5 * r["mu_crit_high"]], [0]],
                    uplims=False, lolims=False, fmt="v", color="k", capsize=0)
        ax.annotate(f"< {r['mu_crit_high']:g}", (r["S_eff"], r["mu_crit_high"]), textcoords="offset points",
                    xytext=(6, 4), fontsize=7)
    if len(closed) >= 2:  # a guide of slope -1 through the softest point
        x0, y0 = closed[0]["S_eff"], mid[0]
        xs = [x0, found[-1]["S_eff"]]
        ax.plot(xs, [y0 * x0 / v for v in xs], color="0.6", ls="--", lw=0.8, label="~ 1 / S_eff")
    ax.axhline(MU_CELLULOSE, color="0.5", ls=":", label="mu of cellulose fibers ~ 0.5")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("S_eff")
    ax.set_ylabel("critical mu_stat")
    ax.set_title("Star test floc, strain 100 (Fig. 5)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "mu_crit.png"), dpi=130)

    if a.frames:
        names = [("intact", "intact (mu_stat at the bracket's upper end)"),
                 ("dispersed", "dispersed (mu_stat at the bracket's lower end)")]
        fig, axes = plt.subplots(2, 3, figsize=(9.6, 6.6))
        for i, (name, label) in enumerate(names):
            files = sorted(glob.glob(os.path.join(a.frames, name, "frame_*.png")))
            for j, f in enumerate(files[:3]):
                axes[i][j].imshow(plt.imread(f))
            for j in range(3):
                axes[i][j].set_axis_off()
            axes[i][0].set_title(label, loc="left", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "star_sheet.png"), dpi=110)

    # The paper's statements and what the sweep shows.
    lows = [r["mu_crit_low"] for r in found]
    highs = [r["mu_crit_high"] for r in found]
    # Falls with S_eff: every bracket lies at or below the one of the next softer fiber (brackets
    # may overlap, within their width), and the stiffest lies wholly below the softest.
    falls = all(lows[k + 1] <= highs[k] for k in range(len(found) - 1)) and highs[-1] < lows[0]
    stiff = [r for r in found if r["S_eff"] >= 1]
    approach = bool(stiff) and max(r["mu_crit_high"] for r in stiff) <= 2 * MU_CELLULOSE
    claims = [
        {"claim": "mu_crit of the star falls as S_eff rises",
         "paper": "As the stiffness increases, the coefficient of friction necessary to hold the "
                  "floc together decreases (Fig. 5)",
         "flocsim": "mu_crit in [" + "], [".join(f"{r['mu_crit_low']:g}, {r['mu_crit_high']:g}"
                                                 for r in found) + "] at S_eff = " +
                    ", ".join(f"{r['S_eff']:g}" for r in found),
         "agrees": falls},
        {"claim": "at S_eff > 1 the friction needed approaches that of cellulose fibers (~0.5)",
         "paper": "for large values of S_eff (> 1) the coefficient of friction necessary ... may "
                  "indeed approach the coefficient of friction values measured experimentally",
         "flocsim": ("mu_crit at S_eff >= 1: " + ", ".join(
                     f"[{r['mu_crit_low']:g}, {r['mu_crit_high']:g}] (S_eff {r['S_eff']:g})"
                     for r in stiff) + f"; read as agreeing if at most 2 x {MU_CELLULOSE}")
                    if stiff else "no S_eff >= 1 in the sweep",
         "agrees": approach},
    ]
    wall = sum(r["wall_s"] or 0 for row in rows for r in row["runs"])
    versions = sorted({r["flocsim_version"] for r in table["rows"]})
    summary = {"sweep": "sweeps/fig5_star.toml", "scene": "scenes/fig5_star.toml",
               "flocsim_version": " ".join(versions),
               "intact": "the five fibers are one contact cluster at strain 100 "
                         "(`flocsim analyze --json`: \"single_floc\")",
               "runs": sum(len(r["runs"]) for r in rows), "wall_s_all_runs": round(wall, 1),
               "points": rows, "claims": claims}
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")
    for c in claims:
        print(f"{'agrees' if c['agrees'] else 'DISAGREES'}: {c['claim']}: {c['flocsim']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
