#!/usr/bin/python3
"""The paper's Fig. 7 from two sweeps: (a) homogeneity against curvature b/R_U (Eq. 9) and nL^3
(sweeps/fig7_curvature.toml, N_seg 5), (b) <n_c>_ss against b/R_U at one nL^3 for N_seg 5 (the
map's column at that nL^3) and N_seg 3 (sweeps/fig7_segments.toml).

  /usr/bin/python3 gallery/fig7-curvature/plot_fig7.py runs/fig7_curvature \\
      --segments runs/fig7_segments --out gallery/fig7-curvature

Writes curvature_map.png (Fig. 7a: filled = flocculated, open = homogeneous, the crowding factor
N on the right axis), n_c.png (Fig. 7b) and summary.json (every point, then the claims). Without
--segments, Fig. 7(b) has the map's N_seg only and the N_seg 3 claim is left undecided. An
unfinished sweep's interim table (`flocsim sweep collect DIR --partial`) is drawn as far as it
goes, its missing points listed in summary.json.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import sweep_table  # noqa: E402

PAPER = {
    "map": "Suspensions flocculate at lower concentrations as the dimensionless fiber curvature "
           "(b/R_U) is increased",
    "straight": "perfectly straight fibers have never been observed to produce heterogeneous "
                "structures in the simulations",
    "n_c": "As b/R_U increases (the fibers become more curved), <n_c>_ss increases",
    "segments": "Flocculation for suspensions of three-segment fibers is shifted to slightly "
                "larger curvatures compared to suspensions with five-segment fibers",
}


def plus_minus(error):
    """' +- error', or nothing where the point has no error (a single run's g(0.01L))."""
    return "" if error is None else f" +- {error:.2f}"


def describe(points):
    out = []
    for p in points:
        out.append({
            "point": p["point"],
            "segments": int(p["scene_values"]["fiber"]["segments"]),
            "theta_eq": float(p["scene_values"]["fiber"]["theta_eq"]),
            "b_over_R_U": sweep_table.curvature(p["scene_values"]),
            "nL3": float(p["suspension.concentration"]),
            "crowding_factor": sweep_table.crowding_factor(float(p["suspension.concentration"])),
            "seeds": p["seeds"],
            "g_001L": p["g_001L"], "g_001L_error": p["g_001L_error"],
            "flocculated": bool(p["flocculated"]),
            "g_002_02L": p.get("g_002_02L"),
            "n_c": p["n_c"], "n_c_error": p["n_c_error"],
            "n_c_fiber_pairs": p.get("n_c_fiber_pairs"),
            "wall_s": p["wall_s"],
            "flocsim_version": p["flocsim_version"],
        })
    return sorted(out, key=lambda q: (q["segments"], q["b_over_R_U"], q["nL3"]))


def lowest_flocculated(points):
    """b/R_U -> the lowest nL^3 that flocculated there (None where none did)."""
    by_curvature = {}
    for p in points:
        key = round(p["b_over_R_U"], 12)
        low = by_curvature.setdefault(key, None)
        if p["flocculated"] and (low is None or p["nL3"] < low):
            by_curvature[key] = p["nL3"]
    return dict(sorted(by_curvature.items()))


def claim_map(points):
    lows = lowest_flocculated(points)
    text = ", ".join(f"b/R_U {c:.4f}: {'none' if v is None else f'{v:g}'}" for c, v in lows.items())
    found = [(c, v) for c, v in lows.items() if v is not None]
    if len(found) < 2:
        return {"claim": "The lowest nL^3 that flocculates falls as b/R_U rises (Fig. 7a)",
                "paper": PAPER["map"],
                "flocsim": f"lowest flocculated nL^3 per curvature: {text}; fewer than two "
                           "curvatures flocculate, so the trend is not tested",
                "agrees": None}
    # Curvatures above the first that flocculates must flocculate too, at no higher nL^3.
    first = found[0][0]
    later = [(c, v) for c, v in lows.items() if c >= first]
    monotone = all(v is not None for _, v in later) and all(
        b[1] <= a[1] for a, b in zip(later, later[1:]))
    falls = later[-1][1] < later[0][1]
    return {"claim": "The lowest nL^3 that flocculates falls as b/R_U rises (Fig. 7a)",
            "paper": PAPER["map"],
            "flocsim": f"lowest flocculated nL^3 per curvature: {text}",
            "agrees": bool(monotone and falls)}


def claim_straight(points):
    straight = [p for p in points if p["theta_eq"] == 0.0]
    if not straight:
        return {"claim": "Straight fibers (b/R_U = 0) do not flocculate", "paper": PAPER["straight"],
                "flocsim": "no straight-fiber point in the map", "agrees": None}
    floc = [p for p in straight if p["flocculated"]]
    worst = max(straight, key=lambda p: p["g_001L"])
    concentrations = ", ".join(f"{p['nL3']:g}" for p in straight)
    return {"claim": "Straight fibers (b/R_U = 0) do not flocculate",
            "paper": PAPER["straight"],
            "flocsim": f"{len(floc)} of {len(straight)} straight-fiber points flocculated "
                       f"(nL^3 {concentrations}); largest g(0.01L) "
                       f"{worst['g_001L']:.2f}{plus_minus(worst['g_001L_error'])} at nL^3 "
                       f"{worst['nL3']:g}",
            "agrees": not floc}


def claim_n_c(column):
    """<n_c>_ss rises with b/R_U: the last point above the first by more than twice their combined
    error, and no fall between neighbours larger than twice theirs."""
    if len(column) < 2:
        return {"claim": "<n_c>_ss rises with b/R_U (Fig. 7b)", "paper": PAPER["n_c"],
                "flocsim": "fewer than two curvatures at this nL^3", "agrees": None}
    pairs = list(zip(column, column[1:]))
    falls = [(a, b) for a, b in pairs
             if a["n_c"] - b["n_c"] > 2.0 * (a["n_c_error"] ** 2 + b["n_c_error"] ** 2) ** 0.5]
    first, last = column[0], column[-1]
    rise = last["n_c"] - first["n_c"]
    rise_error = (first["n_c_error"] ** 2 + last["n_c_error"] ** 2) ** 0.5
    values = ", ".join(f"{p['b_over_R_U']:.4f}: {p['n_c']:.2f} +- {p['n_c_error']:.2f}" for p in column)
    return {"claim": f"<n_c>_ss rises with b/R_U (Fig. 7b, N_seg {column[0]['segments']}, nL^3 "
                     f"{column[0]['nL3']:g})",
            "paper": PAPER["n_c"],
            "flocsim": f"<n_c>_ss by b/R_U: {values}; rise {rise:+.2f} +- {rise_error:.2f}; "
                       f"{len(falls)} significant falls between neighbours",
            "agrees": bool(rise > 2.0 * rise_error and not falls)}


def onset(column):
    """(largest homogeneous b/R_U below the first flocculated one, first flocculated b/R_U)."""
    first = next((p["b_over_R_U"] for p in column if p["flocculated"]), None)
    below = [p["b_over_R_U"] for p in column if not p["flocculated"]
             and (first is None or p["b_over_R_U"] < first)]
    return (max(below) if below else None), first


def claim_segments(five, three):
    if not three:
        return {"claim": "N_seg 3 flocculates at larger b/R_U than N_seg 5 (Fig. 7b)",
                "paper": PAPER["segments"],
                "flocsim": "no N_seg 3 sweep given", "agrees": None}
    (h5, f5), (h3, f3) = onset(five), onset(three)

    def text(h, f, n):
        return (f"N_seg {n}: first flocculated at b/R_U {f:.4f}" if f is not None
                else f"N_seg {n}: no flocs up to b/R_U {h:.4f}") + (
                    f" (homogeneous at {h:.4f})" if f is not None and h is not None else "")
    description = f"{text(h5, f5, 5)}; {text(h3, f3, 3)}"
    if f5 is None:
        return {"claim": "N_seg 3 flocculates at larger b/R_U than N_seg 5 (Fig. 7b)",
                "paper": PAPER["segments"], "flocsim": description + "; N_seg 5 never flocculates "
                "here, so the shift is not tested", "agrees": None}
    # The onsets lie in (h, f] on each series' own grid of curvatures: the shift is decided when
    # the brackets do not overlap.
    claim = "N_seg 3 flocculates at larger b/R_U than N_seg 5 (Fig. 7b)"
    if f3 is None:
        top = max(p["b_over_R_U"] for p in three)
        agrees = True if top >= f5 else None
        note = "" if agrees else f"; N_seg 3 tried only up to {top:.4f}"
    elif h3 is not None and h3 >= f5:
        agrees, note = True, ""
    elif h5 is not None and f3 <= h5:
        agrees, note = False, ""
    else:
        agrees = None
        note = (f"; the onset brackets ({'0' if h3 is None else f'{h3:.4f}'}, {f3:.4f}] and "
                f"({'0' if h5 is None else f'{h5:.4f}'}, {f5:.4f}] overlap: finer curvatures needed")
    return {"claim": claim, "paper": PAPER["segments"], "flocsim": description + note,
            "agrees": agrees}


def plot_map(points, path):
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    x = [p["b_over_R_U"] for p in points]
    y = [p["nL3"] for p in points]
    fill = ["k" if p["flocculated"] else "none" for p in points]
    ax.scatter(x, y, s=60, facecolors=fill, edgecolors="k", linewidths=1.2)
    ax.set_xlabel("b / R_U")
    ax.set_ylabel("nL$^3$")
    ax.set_title("Fig. 7(a): filled = flocculated, open = homogeneous", fontsize=9)
    sweep_table.add_crowding_axis(ax)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_n_c(columns, path):
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    for (segments, column), marker in zip(sorted(columns.items()), ["o", "s", "^"]):
        if not column:
            continue
        x = [p["b_over_R_U"] for p in column]
        ax.errorbar(x, [p["n_c"] for p in column], yerr=[p["n_c_error"] for p in column],
                    color="k", marker=None, ls="-" if segments == 5 else "--", lw=1, capsize=3)
        ax.scatter(x, [p["n_c"] for p in column], marker=marker, s=45, edgecolors="k", zorder=3,
                   facecolors=["k" if p["flocculated"] else "white" for p in column],
                   label=f"N_seg {segments}")
    ax.set_xlabel("b / R_U")
    ax.set_ylabel(r"$\langle n_c \rangle_{ss}$")
    ax.set_title("Fig. 7(b) (filled = flocculated)", fontsize=9)
    ax.legend(frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("map_dir", help="the sweep of sweeps/fig7_curvature.toml")
    ap.add_argument("--segments", help="the sweep of sweeps/fig7_segments.toml (N_seg 3)")
    ap.add_argument("--contacts-at", type=float, default=20.0,
                    help="nL^3 of Fig. 7(b) (default 20, the paper's)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)

    sweep, rows = sweep_table.load(a.map_dir, "sweeps/fig7_curvature.toml")
    points = describe(rows)
    three, sweep3 = [], None
    if a.segments:
        sweep3, rows3 = sweep_table.load(a.segments, "sweeps/fig7_segments.toml")
        three = [p for p in describe(rows3) if abs(p["nL3"] - a.contacts_at) < 1e-9 and p["n_c"] is not None]
    # A point whose runs the engine all stopped has no <n_c> (sweep_table.load): not in Fig. 7(b).
    five = [p for p in points if abs(p["nL3"] - a.contacts_at) < 1e-9 and p["n_c"] is not None]
    segments_of_map = sorted({p["segments"] for p in points})

    plot_map(points, os.path.join(a.out, "curvature_map.png"))
    columns = {segments_of_map[0]: five}
    if three:
        columns[3] = three
    plot_n_c(columns, os.path.join(a.out, "n_c.png"))

    claims = [claim_map(points), claim_straight(points), claim_n_c(five),
              claim_segments(five, three)]
    summary = {
        "study": "Fig. 7: curvature against concentration",
        "sweeps": [sweep.get("sweep_file")] + ([a.segments] if a.segments else []),
        "flocsim_versions": sorted({p["flocsim_version"] for p in points + three}),
        "contacts_at_nL3": a.contacts_at,
        "wall_s": sum(p["wall_s"] for p in points + three),
        "points": points + three,
        # An interim table (`flocsim sweep collect --partial`): the points not yet analysed.
        "missing_points": sweep.get("missing_points", []) + (sweep3.get("missing_points", []) if sweep3 else []),
        "claims": claims,
    }
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")
    if summary["missing_points"]:
        print(f"fig7: interim: {len(summary['missing_points'])} points not analysed yet are left out")
    sweep_table.print_claims("fig7", claims)


if __name__ == "__main__":
    main()
