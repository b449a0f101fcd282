#!/usr/bin/python3
"""Flow cessation from a flocsim sweep (sweeps/flow_cessation.toml).

  /usr/bin/python3 gallery/realistic/plot_flow_cessation.py SWEEP_DIR [--long JSON] [--out DIR]

reads SWEEP_DIR/plan.json and each run's own analysis (runs/<id>/run.json: the per-frame elastic
energy and contacts of `flocsim analyze --json`), and writes OUT/flow_cessation.png (elastic
energy per fiber and <n_c> against the time since the shear stopped, one line per point) and
OUT/summary.json (per point: the energy at the start and the end, the share kept, how much it
still changes over the last fifth of the run; the claims). --long is `flocsim analyze --json` of
a longer run of the fibers' own case (S_eff 0.05, mu_stat 20): the claim is judged on it where
given, since that floc still relaxes at the sweep's end.
"""
import argparse
import os
import sys

from sweep_runs import load, sweep_runs, write_summary

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Trapped: at the end the energy changes by less than this share over the last fifth of the run
# (a plateau), and friction keeps more than TRAPPED_OVER_FRICTIONLESS times what the
# frictionless fibers keep.
PLATEAU_CHANGE = 0.1
TRAPPED_OVER_FRICTIONLESS = 2.0


def trend(time, energy):
    """The energy at the start and the end, the share kept, and its change over the last fifth."""
    last_fifth = next(k for k, t in enumerate(time) if t >= 0.8 * time[-1])
    return {"time": time[-1], "energy_first": energy[0], "energy_end": energy[-1],
            "share_kept": energy[-1] / energy[0],
            "change_over_last_fifth": (energy[-1] - energy[last_fifth]) / energy[last_fifth]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir")
    parser.add_argument("--long", help="analyze --json of a longer run of S_eff 0.05, mu_stat 20")
    parser.add_argument("--out", default="gallery/realistic/flow_cessation")
    a = parser.parse_args()
    runs, versions = sweep_runs(a.sweep_dir, ["strain", "elastic_energy", "n_c_segment_pairs"])
    points = []
    for r in runs:
        ser = r["series"]
        time = [t - ser["strain"][0] for t in ser["strain"]]
        energy, n_c = ser["elastic_energy"], ser["n_c_segment_pairs"]
        points.append({
            "S_eff": r["values"]["fiber.stiffness"], "mu_stat": r["values"]["contact.mu_stat"],
            "run": r["run"], **trend(time, energy),
            "n_c_first": n_c[0], "n_c_end": n_c[-1], "wall_s": r["wall_s"],
            "_time": time, "_energy": energy, "_n_c": n_c})
    points.sort(key=lambda q: (q["S_eff"], q["mu_stat"]))

    long = None  # the longer run of the fibers' own case
    if a.long:
        run = load(a.long)
        cols = run["floc_series_columns"]
        t_i, e_i = cols.index("strain"), cols.index("elastic_energy")
        long_time = [r[t_i] - run["floc_series"][0][t_i] for r in run["floc_series"]]
        long_energy = [r[e_i] for r in run["floc_series"]]
        long = {"S_eff": 0.05, "mu_stat": 20.0, **trend(long_time, long_energy)}

    fig, (ax, ax_n) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    colours = {0.0: "tab:gray", 0.5: "tab:red", 20.0: "tab:blue"}
    for q in points:
        style = "-" if q["S_eff"] < 1 else "--"
        label = f"S_eff {q['S_eff']:g}, mu_stat {q['mu_stat']:g}"
        c = colours.get(q["mu_stat"], "k")
        ax.plot(q["_time"], [e / q["energy_first"] for e in q["_energy"]], style, color=c,
                label=label)
        ax_n.plot(q["_time"], q["_n_c"], style, color=c, label=label)
    ax.set_xlabel("time since the shear stopped [1/gammadot]")
    ax.set_ylabel("elastic energy / its value when the shear stopped")
    ax.set_yscale("log")
    if long:
        ax.plot(long_time, [e / long_energy[0] for e in long_energy], ":", color="tab:blue",
                lw=1.0, label="S_eff 0.05, mu_stat 20, longer run (dt 1e-3)")
    ax.set_ylim(1e-9, 2.0)  # below: the fibers at their equilibrium shapes, to round-off
    ax.set_title("The Fig. 3(a) suspension at strain 150, shear stopped")
    ax.legend(fontsize=7)
    ax_n.set_xlabel("time since the shear stopped [1/gammadot]")
    ax_n.set_ylabel("<n_c> (segment-pair contacts per fiber)")
    ax_n.set_title("contacts")
    fig.tight_layout()
    os.makedirs(a.out, exist_ok=True)
    fig.savefig(os.path.join(a.out, "flow_cessation.png"), dpi=120)

    def at(s_eff, mu):
        return next(q for q in points if q["S_eff"] == s_eff and q["mu_stat"] == mu)

    def text(q):
        return (f"S_eff {q['S_eff']:g}, mu_stat {q['mu_stat']:g}: keeps {100 * q['share_kept']:.3g} % "
                f"of its elastic energy at time {q['time']:g} ({q['energy_end']:.3g} of "
                f"{q['energy_first']:.3g} eta0 gammadot b^3 per fiber), changing "
                f"{100 * q['change_over_last_fifth']:+.2g} % over the last fifth")

    own, frictionless = at(0.05, 20.0), at(0.05, 0.0)
    judged = long or own
    trapped = (abs(judged["change_over_last_fifth"]) < PLATEAU_CHANGE and
               judged["share_kept"] > TRAPPED_OVER_FRICTIONLESS * frictionless["share_kept"])
    claims = [
        {"claim": "a floc formed in shear stays trapped in an elastically strained configuration "
                  "when the shear stops",
         "paper": "Flocs formed in simple shear become trapped in elastically strained "
                  "configurations upon cessation of shear (Sec. 3.1, after Schmid et al. 2000)",
         "flocsim": text(own) + ("; the longer run: " + text(long) if long else "") +
                    "; without friction: " + text(frictionless) +
                    f". Read as trapped if the energy changes by less than "
                    f"{100 * PLATEAU_CHANGE:g} % over the last fifth and friction keeps more "
                    f"than {TRAPPED_OVER_FRICTIONLESS:g} times the frictionless share",
         "agrees": bool(trapped)},
    ]
    summary = {
        "sweep": "sweeps/flow_cessation.toml", "scene": "scenes/flow_cessation.toml",
        "state": "tests/data/fig3a_floc_state.h5: Fig. 3(a) seed 1 at strain 150 (160 fibers, "
                 "2 L box, a 93-fiber floc joined to its own image)",
        "flocsim_version": " ".join(versions),
        "runs": len(points), "wall_s_all_runs": round(sum(q["wall_s"] or 0 for q in points), 1),
        "points": [{k: v for k, v in q.items() if not k.startswith("_")} for q in points],
        "longer_run": long, "claims": claims}
    write_summary(a.out, summary, [text(q) for q in points])
    return 0


if __name__ == "__main__":
    sys.exit(main())
