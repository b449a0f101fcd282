#!/usr/bin/python3
"""The paper's Fig. 6 from the sweep sweeps/fig6_stiffness.toml: the threshold concentration
(nL^3)_thr, the lowest nL^3 that flocculates at strain 1500, against 1/S_eff, one bisection on
nL^3 per stiffness.

  /usr/bin/python3 gallery/fig6-stiffness/plot_fig6.py runs/fig6_stiffness --out gallery/fig6-stiffness

Writes threshold.png (each bracket as an error bar from the highest homogeneous to the lowest
flocculated nL^3; a stiffness that flocculates at both ends of the search as a bound below the
lower end, one that flocculates at neither as a bound above the upper end; the crowding factor N
on the right axis) and summary.json (every stiffness's bracket and points, then the claims).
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
    "rises": "The threshold concentration increases as 1/S_eff increases",
    "none": "no flocs observed for 1/S_eff >~ 500",
}
NO_FLOCS_FROM = 500.0  # 1/S_eff from which the paper saw no flocs


def thresholds(search):
    """Per stiffness: 1/S_eff and the bracket of (nL^3)_thr. kind is "bracket" (homogeneous at
    low, flocculated at high), "below" (flocculated at both ends: (nL^3)_thr <= low) or "none"
    (homogeneous at both ends: no flocs up to high)."""
    if search.get("key") != "suspension.concentration":
        raise SystemExit(f"the search is on {search.get('key')}, not suspension.concentration")
    out = []
    for s in search["searches"]:
        stiffness = float(s["values"]["fiber.stiffness"])
        ends = sorted(s["rounds"][0], key=lambda r: r["value"])
        if s["found"]:
            kind, low, high = "bracket", float(s["low"]), float(s["high"])
        elif all(r["flocculated"] for r in ends):
            kind, low, high = "below", None, float(ends[0]["value"])
        elif not any(r["flocculated"] for r in ends):
            kind, low, high = "none", float(ends[-1]["value"]), None
        else:
            raise SystemExit(f"S_eff {stiffness}: the search stopped before its bracket was found; "
                             "run the sweep again to finish it")
        out.append({"stiffness": stiffness, "inverse_stiffness": 1.0 / stiffness, "kind": kind,
                    "homogeneous_at": low, "flocculated_at": high,
                    "points": [r["point"] for rnd in s["rounds"] for r in rnd]})
    return sorted(out, key=lambda t: t["inverse_stiffness"])


def describe(t):
    if t["kind"] == "bracket":
        return f"1/S_eff {t['inverse_stiffness']:.3g}: ({t['homogeneous_at']:.3g}, {t['flocculated_at']:.3g}]"
    if t["kind"] == "below":
        return f"1/S_eff {t['inverse_stiffness']:.3g}: <= {t['flocculated_at']:.3g}"
    return f"1/S_eff {t['inverse_stiffness']:.3g}: none up to {t['homogeneous_at']:.3g}"


def claim_rises(ts):
    """The threshold does not fall as 1/S_eff rises: every softer stiffness's bracket reaches at
    least as high as every stiffer one's lower end, and across the whole range it rises."""
    text = "; ".join(describe(t) for t in ts)
    claim = "(nL^3)_thr rises with 1/S_eff (Fig. 6)"
    # Lower and upper bounds of (nL^3)_thr per stiffness (no flocs: above the search's top).
    bounds = []
    for t in ts:
        if t["kind"] == "bracket":
            bounds.append((t["homogeneous_at"], t["flocculated_at"]))
        elif t["kind"] == "below":
            bounds.append((0.0, t["flocculated_at"]))
        else:
            bounds.append((t["homogeneous_at"], float("inf")))
    decided = [t for t in ts if t["kind"] != "none"]
    if len(ts) < 2 or len(decided) < 1:
        return {"claim": claim, "paper": PAPER["rises"], "flocsim": text + "; too few thresholds "
                "to test the trend", "agrees": None}
    never_falls = all(bounds[j][1] >= bounds[i][0] for i in range(len(ts)) for j in range(i + 1, len(ts)))
    rises = bounds[-1][0] >= bounds[0][1]
    return {"claim": claim, "paper": PAPER["rises"], "flocsim": text,
            "agrees": bool(never_falls and rises)}


def claim_none(ts):
    soft = [t for t in ts if t["inverse_stiffness"] >= NO_FLOCS_FROM]
    stiff = [t for t in ts if t["inverse_stiffness"] < NO_FLOCS_FROM]
    claim = f"No flocs at 1/S_eff >= {NO_FLOCS_FROM:g}, flocs below it (Fig. 6)"
    if not soft or not stiff:
        return {"claim": claim, "paper": PAPER["none"], "flocsim": "the sweep has no stiffness on "
                "one side of 1/S_eff = 500", "agrees": None}
    text = "; ".join(describe(t) for t in ts)
    return {"claim": claim, "paper": PAPER["none"], "flocsim": text,
            "agrees": all(t["kind"] == "none" for t in soft) and any(t["kind"] != "none" for t in stiff)}


def plot(ts, path):
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    for t in ts:
        x = t["inverse_stiffness"]
        if t["kind"] == "bracket":
            lo, hi = t["homogeneous_at"], t["flocculated_at"]
            mid = 0.5 * (lo + hi)
            ax.errorbar([x], [mid], yerr=[[mid - lo], [hi - mid]], fmt="o", color="k", capsize=4)
        elif t["kind"] == "below":
            ax.plot([x], [t["flocculated_at"]], marker="v", color="k", ls="none", ms=8)
        else:
            ax.plot([x], [t["homogeneous_at"]], marker="^", mfc="white", mec="k", ls="none", ms=8)
    ax.set_xscale("log")
    ax.set_xlabel(r"1 / S$^{eff}$  ($\propto \eta_0$)")
    ax.set_ylabel(r"(nL$^3$)$_{thr}$")
    ax.set_title("Fig. 6: bars = brackets; v = below the lowest tried; ^ = no flocs up to", fontsize=8)
    sweep_table.add_crowding_axis(ax)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir", help="the sweep of sweeps/fig6_stiffness.toml")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    search_path = os.path.join(a.sweep_dir, "search.json")
    if not os.path.exists(search_path):
        raise SystemExit(f"{search_path}: missing; run the sweep first "
                         f"(flocsim sweep run sweeps/fig6_stiffness.toml -o {a.sweep_dir})")
    with open(search_path) as f:
        search = json.load(f)
    sweep, rows = sweep_table.load(a.sweep_dir, "sweeps/fig6_stiffness.toml")
    ts = thresholds(search)
    by_point = {r["point"]: r for r in rows}
    for t in ts:
        t["points"] = [{
            "nL3": float(by_point[p]["suspension.concentration"]),
            "crowding_factor": sweep_table.crowding_factor(float(by_point[p]["suspension.concentration"])),
            "flocculated": bool(by_point[p]["flocculated"]),
            "g_001L": by_point[p]["g_001L"], "g_001L_error": by_point[p]["g_001L_error"],
            "n_c": by_point[p]["n_c"], "n_c_error": by_point[p]["n_c_error"],
            "seeds": by_point[p]["seeds"], "wall_s": by_point[p]["wall_s"],
            "flocsim_version": by_point[p]["flocsim_version"],
        } for p in t["points"] if p in by_point]
    plot(ts, os.path.join(a.out, "threshold.png"))
    claims = [claim_rises(ts), claim_none(ts)]
    summary = {
        "study": "Fig. 6: threshold concentration against 1/S_eff",
        "sweep": sweep.get("sweep_file"),
        "flocsim_versions": sorted({r["flocsim_version"] for r in rows}),
        "wall_s": sum(r["wall_s"] for r in rows),
        "thresholds": ts,
        "missing_points": sweep.get("missing_points", []),
        "claims": claims,
    }
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")
    sweep_table.print_claims("fig6", claims)


if __name__ == "__main__":
    main()
