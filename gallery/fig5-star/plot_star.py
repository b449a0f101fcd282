#!/usr/bin/python3
"""Fig. 5 of the paper from flocsim star sweeps (sweeps/fig5_star.toml, sweeps/star_stiff.toml).

  /usr/bin/python3 gallery/fig5-star/plot_star.py SWEEP_DIR [SWEEP_DIR ...] [--frames DIR]
      [--out DIR] [--paper-max S_EFF] [--title TEXT]

reads each SWEEP_DIR/search.json (one bisection on mu_stat per S_eff), plan.json and the point
analyses, and writes OUT/mu_crit.png (mu_crit against S_eff, each bracket as an error bar; where
two sweeps bisect the same S_eff, the narrower bracket; above --paper-max shaded as the
experiments' range), OUT/star_sheet.png (from --frames DIR/{intact,dispersed}/frame_*.png, when
given) and OUT/summary.json (brackets, runs, claims).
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
# S_eff of wood fibers sheared in water by the paper's estimate (Sec. 3.2: "S_eff ~ 4").
S_EFF_WOOD = 4.0


def load(path):
    with open(path) as f:
        return json.load(f)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dirs", nargs="+", metavar="SWEEP_DIR")
    parser.add_argument("--frames", help="folder with intact/ and dispersed/ frame PNGs")
    parser.add_argument("--out", default="gallery/fig5-star")
    parser.add_argument("--paper-max", type=float,
                        help="shade S_eff above this (the paper: experiments lie at S_eff > 1)")
    parser.add_argument("--title", default="Star test floc, strain 100 (Fig. 5)")
    a = parser.parse_args()

    by_s_eff = {}
    sweeps, versions, wall = [], set(), 0.0
    for d in a.sweep_dirs:
        search = load(os.path.join(d, "search.json"))
        plan = load(os.path.join(d, "plan.json"))
        table = load(os.path.join(d, "sweep.json"))
        sweeps.append("sweeps/" + os.path.basename(plan.get("sweep_file", plan["sweep"] + ".toml")))
        versions.update(r["flocsim_version"] for r in table["rows"])
        run_of_point = {p["id"]: p["runs"][0]["id"] for p in plan["points"]}
        wall_of_point = {r["point"]: r["wall_s"] for r in table["rows"]}
        for one in search["searches"]:
            s_eff = one["values"]["fiber.stiffness"]
            runs = []
            for rnd in one["rounds"]:
                for r in rnd:
                    p = load(os.path.join(d, "points", r["point"] + ".json"))
                    runs.append({"mu_stat": r["value"], "intact": r["single_floc"],
                                 "sweep": plan["sweep"], "point": r["point"],
                                 "run": run_of_point[r["point"]],
                                 "largest_cluster": max(p["flocs"]) if p["flocs"] else 1,
                                 "spread_first_L": p["largest_center_distance_first"],
                                 "spread_last_L": p["largest_center_distance_last"],
                                 "wall_s": wall_of_point.get(r["point"])})
                    wall += wall_of_point.get(r["point"]) or 0.0
            row = {"S_eff": s_eff, "found": one["found"], "mu_crit_low": one.get("low"),
                   "mu_crit_high": one.get("high"), "sweep": plan["sweep"], "runs": runs}
            kept = by_s_eff.get(s_eff)
            if kept is None:
                by_s_eff[s_eff] = row
                continue
            # Two bisections of one S_eff: the narrower found bracket, with the runs of both.
            row["runs"] += kept["runs"]
            width = lambda r: (r["mu_crit_high"] - r["mu_crit_low"]) if r["found"] else float("inf")
            if width(row) < width(kept):
                by_s_eff[s_eff] = row
            else:
                kept["runs"] = row["runs"]
    rows = list(by_s_eff.values())
    for row in rows:
        row["runs"].sort(key=lambda r: r["mu_stat"])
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
    if a.paper_max is not None and found[-1]["S_eff"] > a.paper_max:
        ax.axvspan(a.paper_max, found[-1]["S_eff"] * 1.3, color="0.92", zorder=0,
                   label=f"S_eff > {a.paper_max:g}: experiments' range (Sec. 3.2)")
        ax.axvline(S_EFF_WOOD, color="tab:brown", ls="-.", lw=0.8,
                   label="wood fibers in water, S_eff ~ 4")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("S_eff")
    ax.set_ylabel("critical mu_stat")
    ax.set_title(a.title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(a.out, exist_ok=True)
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
    # Where neighbouring stiffnesses give the same bracket, mu_crit has stopped falling there.
    flat = [(found[k]["S_eff"], found[k + 1]["S_eff"]) for k in range(len(found) - 1)
            if (found[k]["mu_crit_low"], found[k]["mu_crit_high"]) ==
            (found[k + 1]["mu_crit_low"], found[k + 1]["mu_crit_high"])]
    flat_text = "".join(f"; the same bracket at S_eff {x:g} and {y:g}: flat there" for x, y in flat)
    claims = [
        {"claim": "mu_crit of the star falls as S_eff rises",
         "paper": "As the stiffness increases, the coefficient of friction necessary to hold the "
                  "floc together decreases (Fig. 5)",
         "flocsim": "mu_crit in [" + "], [".join(f"{r['mu_crit_low']:g}, {r['mu_crit_high']:g}"
                                                 for r in found) + "] at S_eff = " +
                    ", ".join(f"{r['S_eff']:g}" for r in found) + flat_text,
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
    wood = [r for r in found if r["S_eff"] >= S_EFF_WOOD]
    if wood:
        at = min(wood, key=lambda r: r["S_eff"])
        claims.append(
            {"claim": "at the S_eff of wood fibers sheared in water (~4) the friction of cellulose "
                      "fibers (~0.5) holds the star",
             "paper": "typical wood fibers sheared in water give S_eff ~ 4 ... the coefficient of "
                      "friction necessary to see flocculation ... may indeed approach the values "
                      "measured experimentally (~0.5); not simulated (it needed gammadot dt < 1e-8)",
             "flocsim": f"mu_crit in [{at['mu_crit_low']:g}, {at['mu_crit_high']:g}] at S_eff "
                        f"{at['S_eff']:g}" + "".join(
                            f"; [{r['mu_crit_low']:g}, {r['mu_crit_high']:g}] at {r['S_eff']:g}"
                            for r in wood if r is not at),
             "agrees": at["mu_crit_high"] <= MU_CELLULOSE})
    summary = {"sweep": ", ".join(sweeps), "scene": "scenes/fig5_star.toml",
               "flocsim_version": " ".join(sorted(versions)),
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
