#!/usr/bin/python3
"""Flocs against strain for Fig. 3(a) runs, and the summary of the forming floc (issue: Fig. 3
settled, item 5). Reads `flocsim analyze --json` of each run (the first: the run drawn in the
picture sequence) and writes OUT/flocs_over_strain.png and OUT/summary.json, which ends in the
gallery's claims list.

  /usr/bin/python3 gallery/fig3-forming/plot_floc_series.py forming.json [more.json ...] --out DIR

Per frame (floc_series): flocs of two or more fibers and of at least 10 % of the fibers, the
largest floc's share of the fibers and whether it is joined to its own image (spans the box),
and <n_c> two ways: segment-pair contacts per fiber (DESIGN, the engine's <n_c>) and distinct
other fibers touched per fiber (Meyer and Wahren's "held by at least three other fibers").
"""
import argparse
import json
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

PAPER_N_C = 3.0
N_C_TOLERANCE = 0.75  # 25 %: the paper reads <n_c> ~ 3 off its Fig. 4(b)


def columns(run):
    names = run["floc_series_columns"]
    rows = run["floc_series"]
    return {name: [row[k] for row in rows] for k, name in enumerate(names)}


def window_rows(run):
    c = columns(run)
    keep = [k for k, s in enumerate(c["strain"]) if run["from_strain"] - 1e-9 <= s <= run["to_strain"] + 1e-9]
    return {name: [values[k] for k in keep] for name, values in c.items()}


def mean(values):
    return sum(values) / len(values) if values else float("nan")


def run_summary(path, run):
    w = window_rows(run)
    n = run["fibers"]
    S = {m["mode"]: {"S": m["S"], "error": m["error"], "k_side": m["k_side"]} for m in run["structure_factor"]}
    return {
        "file": os.path.basename(path),
        "fibers": n,
        "box": run["box"],
        "strain_reached": run["strain_reached"],
        "window": [run["from_strain"], run["to_strain"]],
        "g_001L": run["g_001L"],
        "g_001L_pairs": run["g_001L_pairs"], "g_001L_ideal_pairs": run["g_001L_ideal_pairs"],
        "g_002_02L": run["g_band"]["mean"], "g_002_02L_error": run["g_band"]["error"],
        "S_k_min": S,
        "n_c": run["n_c"],
        "n_c_segment_pairs": run["n_c_segment_pairs"],
        "n_c_fiber_pairs": run["n_c_fibers"],
        "large_flocs_per_frame": mean(w["large_flocs"]),
        "two_large_flocs_share": mean([1.0 if x == 2 else 0.0 for x in w["large_flocs"]]),
        "large_flocs_last_frame": w["large_flocs"][-1] if w["large_flocs"] else None,
        "flocs_per_frame": mean(w["flocs"]),
        "largest_share": mean([x / n for x in w["largest"]]),
        "largest_spans_share": mean(w["largest_spans"]),
        "n_c_steady": run["steady"],
        "elastic_energy_per_fiber": run["elastic_energy"],
        "floc_size_distribution": run["floc_size_distribution"],
    }


def plot(runs, labels, out):
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 10.5), sharex=True)
    for k, (run, label) in enumerate(zip(runs, labels)):
        c = columns(run)
        n = run["fibers"]
        colour = f"C{k}"
        width = 1.6 if k == 0 else 0.9
        axes[0].step(c["strain"], c["large_flocs"], where="post", color=colour, lw=width, label=label)
        axes[0].step(c["strain"], c["flocs"], where="post", color=colour, lw=0.5, alpha=0.4)
        share = [x / n for x in c["largest"]]
        axes[1].plot(c["strain"], share, color=colour, lw=width)
        spanning = [(s, v) for s, v, sp in zip(c["strain"], share, c["largest_spans"]) if sp]
        if spanning:
            axes[1].plot(*zip(*spanning), "o", ms=2.5, color=colour)
        axes[2].plot(c["strain"], c["n_c_segment_pairs"], color=colour, lw=width)
        axes[2].plot(c["strain"], c["n_c_fibers"], color=colour, lw=width, ls="--")
        if "elastic_energy" in c:
            axes[3].plot(c["strain"], c["elastic_energy"], color=colour, lw=width)
    axes[0].axhline(2, color="0.3", lw=0.8, ls=":")
    axes[0].set_ylabel("flocs (>= 10 % of fibers;\nfaint: >= 2 fibers)")
    axes[0].legend(fontsize=7, loc="upper right")
    axes[1].set_ylabel("largest floc / N_fib\n(dots: joined to its image)")
    axes[1].set_ylim(0, 1.02)
    axes[2].axhline(PAPER_N_C, color="0.3", lw=0.8, ls=":")
    axes[2].set_ylabel("<n_c>: segment pairs (solid),\nother fibers (dashed)")
    axes[3].set_ylabel("elastic energy per fiber\n[eta0 gammadot b^3]")
    axes[3].set_xlabel("strain")
    axes[0].set_title("Fig. 3(a), 2 L box: flocs against strain (dotted: the paper's two flocs, <n_c> ~ 3)",
                      fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "flocs_over_strain.png"), dpi=110)


STEADY_FROM = 300  # runs shorter than this are drawn, but not judged against the steady state


def claims(all_summaries):
    first = all_summaries[0]
    summaries = [s for s in all_summaries if s["strain_reached"] >= STEADY_FROM] or all_summaries
    reached = min(s["strain_reached"] for s in summaries)
    steady_note = ("" if reached >= 1000 else
                   f"; the runs reach strain {reached:.0f}, short of the paper's steady state (> 1000)")
    large = mean([s["large_flocs_per_frame"] for s in summaries])
    seg = mean([s["n_c_segment_pairs"]["mean"] for s in summaries])
    fib = mean([s["n_c_fiber_pairs"]["mean"] for s in summaries])
    windows = ", ".join(f"{s['window'][0]:.0f}-{s['window'][1]:.0f}" for s in summaries)
    spans = mean([s["largest_spans_share"] for s in summaries])
    S_grad = first["S_k_min"]["gradient"]
    return [
        {"claim": "Fig. 3(a) is flocculated by the criterion g(0.01L) >= 3",
         "paper": "g(0.01L) ~ 9 for the flocculated suspension (Fig. 4(a)); >= 3 is flocculated",
         "flocsim": f"the drawn run alone over strain {first['window'][0]:.0f}-{first['window'][1]:.0f}: "
                    f"g(0.01L) = {first['g_001L']:.2f} (the first bin, r < 0.02 L = 3 b, holds "
                    f"{first['g_001L_pairs']:.0f} centre pairs of the window's frames against "
                    f"{first['g_001L_ideal_pairs']:.1f} for an ideal gas), while g(0.02-0.2L) = "
                    f"{first['g_002_02L']:.2f} +- {first['g_002_02L_error']:.2f} and S(k) along the "
                    f"gradient = {S_grad['S']:.1f} +- {S_grad['error']:.1f} (ideal gas 1 for both); "
                    f"one run's g(0.01L) decides nothing (pooled realisations: gallery/fig3)",
         "agrees": first["g_001L"] >= 3.0},
        {"claim": "Fig. 3(a) holds two flocs",
         "paper": "two fiber flocs apparent in the simulation box",
         "flocsim": f"{large:.2f} flocs of >= 10 % of the fibers per frame over the windows (strain "
                    f"{windows}; {len(summaries)} run(s) reaching strain {STEADY_FROM} or more); the "
                    f"largest is joined to its own image in "
                    f"{100 * spans:.0f} % of those frames; exactly two in "
                    f"{100 * mean([s['two_large_flocs_share'] for s in summaries]):.0f} % of them, and "
                    f"{', '.join(str(s['large_flocs_last_frame']) for s in summaries)} in the last "
                    f"frame{steady_note}",
         "agrees": 1.5 <= large <= 2.5},
        {"claim": "<n_c> ~ 3 at steady state, counted as segment-pair contacts per fiber (DESIGN)",
         "paper": "<n_c> ~ 3 (Fig. 4(b))",
         "flocsim": f"<n_c> = {seg:.2f} segment pairs per fiber (mean of the runs' windows; "
                    f"agreement within {N_C_TOLERANCE}){steady_note}",
         "agrees": abs(seg - PAPER_N_C) <= N_C_TOLERANCE},
        {"claim": "<n_c> ~ 3 read as Meyer and Wahren's network: each fiber held by at least three "
                  "other fibers",
         "paper": "<n_c> ~ 3, consistent with each fiber in contact with at least three others",
         "flocsim": f"{fib:.2f} distinct other fibers touched per fiber (mean of the runs' windows; "
                    f"agreement within {N_C_TOLERANCE}){steady_note}",
         "agrees": abs(fib - PAPER_N_C) <= N_C_TOLERANCE},
        {"claim": "in the flocculated system <n_c> rises to a steady value over a strain of several "
                  "hundred",
         "paper": "<n_c> increases to a constant steady-state value over a strain of several hundred",
         "flocsim": f"the plateau test of `flocsim analyze` over the window of the drawn run (strain "
                    f"{first['window'][0]:.0f}-{first['window'][1]:.0f}): "
                    f"{'steady' if first['n_c_steady'] else 'not steady'}"
                    + ("" if first["strain_reached"] >= 300 else
                       f"; a run to strain {first['strain_reached']:.0f} cannot show a rise over "
                       "several hundred"),
         "agrees": bool(first["n_c_steady"]) and first["strain_reached"] >= 300},
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("jsons", nargs="+")
    ap.add_argument("--labels", default="", help="comma-separated, one per file")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    runs = [json.load(open(p)) for p in args.jsons]
    labels = args.labels.split(",") if args.labels else [
        ("drawn run: " if k == 0 else "") + os.path.basename(p) for k, p in enumerate(args.jsons)]
    plot(runs, labels, args.out)
    summaries = [run_summary(p, r) for p, r in zip(args.jsons, runs)]
    summary = {"case": "fig3a", "box": runs[0]["box"], "runs": summaries, "claims": claims(summaries)}
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    for c in summary["claims"]:
        print(f"{'agrees' if c['agrees'] else 'DISAGREES'}: {c['claim']}: {c['flocsim']}")


if __name__ == "__main__":
    main()
