#!/usr/bin/python3
"""Floc strength from a flocsim sweep of one extracted floc (sweeps/floc_strength.toml).

  /usr/bin/python3 gallery/realistic/plot_floc_strength.py SWEEP_DIR [--out DIR]

reads SWEEP_DIR/plan.json and each run's own analysis (runs/<id>/run.json: the per-frame floc
series of `flocsim analyze --json`), and writes OUT/floc_strength.png (the largest floc's share of
the floc's first-frame fibers, and the elastic energy per fiber, against strain, one line per
point) and OUT/summary.json (per point: when the floc was down to 3/4 and to 1/2 of its fibers;
the claims).
"""
import argparse
import os
import sys

from sweep_runs import sweep_runs, write_summary

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Shares of the first frame's floc at which the floc counts as a quarter and half dispersed.
QUARTER, HALF = 0.75, 0.5
# A fiber that leaves the floc's edge meets the floc's periodic image after a strain of about
# box side / 1.5 L (scenes/floc_strength.toml); dispersal is compared before that.
EDGE_FROM_CENTRE_L = 1.5


def first_strain_at_or_below(series, share):
    """First strain at which the largest floc holds <= share of the first frame's; None if never."""
    n0 = series[0][1]
    for strain, largest in series:
        if largest <= share * n0:
            return strain
    return None


def sooner(a, b):
    """Whether dispersal times a (a point) come before b's: first the half time, then the
    quarter time, then the share kept at the end (None = not reached within the run)."""
    for key in ("halved_at", "quarter_at"):
        ta, tb = a[key], b[key]
        if ta is not None or tb is not None:
            return ta is not None and (tb is None or ta < tb)
    return a["share_kept_end"] < b["share_kept_end"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir")
    parser.add_argument("--out", default="gallery/realistic/floc_strength")
    a = parser.parse_args()
    runs, versions = sweep_runs(a.sweep_dir, ["strain", "largest", "elastic_energy"])
    points = []
    for r in runs:
        run, ser = r["analysis"], r["series"]
        series = list(zip(ser["strain"], ser["largest"]))
        energy = list(zip(ser["strain"], ser["elastic_energy"]))
        n0 = series[0][1]
        points.append({
            "S_eff": r["values"]["fiber.stiffness"], "mu_stat": r["values"]["contact.mu_stat"],
            "run": r["run"], "fibers_first": n0,
            "fibers_end": series[-1][1], "strain_reached": run["strain_reached"],
            "share_kept_end": series[-1][1] / n0,
            "quarter_at": first_strain_at_or_below(series, QUARTER),
            "halved_at": run["largest_floc_halved_at"],
            "elastic_energy_first": energy[0][1], "elastic_energy_end": energy[-1][1],
            "box_L": run["box"], "wall_s": r["wall_s"],
            "_series": series, "_energy": energy})
    points.sort(key=lambda q: (q["S_eff"], q["mu_stat"]))
    if len({q["fibers_first"] for q in points}) != 1:
        print("plot_floc_strength: the runs do not start from the same floc", file=sys.stderr)
        return 1
    box_L = points[0]["box_L"]
    reencounter = box_L / EDGE_FROM_CENTRE_L

    fig, (ax, ax_e) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    colours = {0.5: "tab:red", 20.0: "tab:blue"}
    for q in points:
        style = "-" if q["S_eff"] < 1 else "--"
        label = f"S_eff {q['S_eff']:g}, mu_stat {q['mu_stat']:g}"
        c = colours.get(q["mu_stat"], "k")
        ax.plot([s for s, _ in q["_series"]], [n / q["fibers_first"] for _, n in q["_series"]],
                style, color=c, label=label)
        ax_e.plot([s for s, _ in q["_energy"]], [e for _, e in q["_energy"]], style, color=c,
                  label=label)
    ax.axhline(HALF, color="0.6", ls=":", lw=0.8)
    ax.axvspan(reencounter, max(q["strain_reached"] for q in points), color="0.93", zorder=0,
               label="fibers may meet the floc's image")
    ax.set_xlabel("strain")
    ax.set_ylabel("largest floc / fibers of the extracted floc")
    ax.set_ylim(0, 1.05)
    ax.set_title(f"A Fig. 3(a) floc of {points[0]['fibers_first']} fibers alone in shear")
    ax.legend(fontsize=7)
    ax_e.set_xlabel("strain")
    ax_e.set_ylabel("elastic energy per fiber [eta0 gammadot b^3]")
    ax_e.set_yscale("log")
    ax_e.set_title("energy stored in the joints")
    fig.tight_layout()
    os.makedirs(a.out, exist_ok=True)
    fig.savefig(os.path.join(a.out, "floc_strength.png"), dpi=120)

    def at(s_eff, mu):
        return next(q for q in points if q["S_eff"] == s_eff and q["mu_stat"] == mu)

    def text(q):
        h = f"halved at strain {q['halved_at']:g}" if q["halved_at"] is not None else \
            f"not halved by strain {q['strain_reached']:g}"
        t = f"3/4 at {q['quarter_at']:g}" if q["quarter_at"] is not None else "never 3/4"
        return (f"S_eff {q['S_eff']:g}, mu_stat {q['mu_stat']:g}: {h}, {t}, "
                f"{q['fibers_end']} of {q['fibers_first']} at the end")

    s_effs = sorted({q["S_eff"] for q in points})
    mus = sorted({q["mu_stat"] for q in points})
    base = at(0.05, 20.0)
    slow = base["halved_at"] is None or base["halved_at"] > reencounter / 2
    by_stiffness = [sooner(at(s_effs[0], mu), at(s_effs[-1], mu)) for mu in mus]
    by_friction = [sooner(at(s, mus[0]), at(s, mus[-1])) for s in s_effs]
    claims = [
        {"claim": "a floc extracted from the box into unbounded shear disperses slowly",
         "paper": "When the flocs are extracted from the simulation box and placed in an unbounded "
                  "shear flow, the floc slowly disperses (Sec. 3.1, after Schmid et al. 2000)",
         "flocsim": text(base) + f"; read as slow if it keeps half its fibers for more than "
                                 f"strain {reencounter / 2:.3g} (half the strain at which a "
                                 f"leaving fiber meets the floc's image)",
         "agrees": bool(slow and base["fibers_end"] < base["fibers_first"])},
        {"claim": "with a lower S_eff the floc disperses much more rapidly",
         "paper": "If the effective fiber stiffness ... is reduced, the fibers disperse much more "
                  "rapidly",
         "flocsim": "; ".join(text(q) for q in points) + ". Here the floc formed at S_eff 0.05 "
                    "and is then given the other stiffness: at S_eff 4 its bent fibers store 80 "
                    "times the energy, which the paper's flocs (formed at their own stiffness) "
                    "did not",
         "agrees": all(by_stiffness)},
        {"claim": "with a lower mu_stat the floc disperses much more rapidly",
         "paper": "If ... the coefficient of friction is reduced, the fibers disperse much more "
                  "rapidly",
         "flocsim": "; ".join(text(q) for q in points),
         "agrees": all(by_friction)},
    ]
    summary = {
        "sweep": "sweeps/floc_strength.toml", "scene": "scenes/floc_strength.toml",
        "floc": "the 93-fiber floc of tests/data/fig3a_floc_state.h5 (Fig. 3(a), strain 150), "
                "joined to its own image in the 2 L box, cut open by `flocsim extract --margin 2`",
        "flocsim_version": " ".join(versions),
        "box_L": box_L, "image_reached_at_strain": round(reencounter, 3),
        "runs": len(points), "wall_s_all_runs": round(sum(q["wall_s"] or 0 for q in points), 1),
        "points": [{k: v for k, v in q.items() if not k.startswith("_")} for q in points],
        "claims": claims}
    write_summary(a.out, summary, [text(q) for q in points])
    return 0


if __name__ == "__main__":
    sys.exit(main())
