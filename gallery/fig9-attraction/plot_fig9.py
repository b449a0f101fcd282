#!/usr/bin/python3
"""The paper's Fig. 9 and Sec. 3.5 from two sweeps: g(r) of the Fig. 3(a) fibers (5, 75, 20,
0.05, 0.8, 0.7, mu_kin 0) with purely repulsive contacts (A_N = 0) and with weak attraction
(A_N = 9) at mu_stat 1 and 5 (sweeps/fig9_gr.toml), and mu_min for each A_N, one bisection on
mu_stat per A_N (sweeps/fig9_attraction.toml).

  /usr/bin/python3 gallery/fig9-attraction/plot_fig9.py runs/fig9_gr \\
      --mu-min runs/fig9_attraction --out gallery/fig9-attraction

Writes g_r.png (Fig. 9: g(r) of the fiber centres per (A_N, mu_stat)) and summary.json (every
point, each A_N's mu_min bracket, then the claims). Without --mu-min, or while a bisection is
open, the mu_min claim is left undecided; an interim table (`flocsim sweep collect DIR
--partial`) is drawn as far as it goes, the claims of its missing points left undecided.

The claims' rules, fixed before the runs were made:
- "flocculates" / "homogeneous": the pooled g(0.01L) >= 3 / < 3.
- "slightly higher g(0.01L) with attraction at mu_stat 5": g(0.01L) at A_N 9 above A_N 0's
  (the sign; at two realisations a point g(0.01L) counts a handful of pairs, so its size is
  reported, not tested).
- "attraction does not significantly alter mu_min": the two brackets (low, high] overlap or
  touch; apart by more than the wider bracket's width, it disagrees; in between, undecided.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import sweep_table  # noqa: E402

PAPER = {
    "floc5": "With mu_stat = 5, suspensions with and without attractive forces flocculate",
    "higher": "The fibers with weak attractive forces have a slightly higher probability of having "
              "small separations ... (g(r = 0.01L) ~ 8 and g(r = 0.01L) ~ 6 for A_N = 9 and A_N = 0)",
    "homog1": "for mu_stat = 1 < mu_min ~ 5, the pair distribution functions reflect a homogeneous "
              "structure for both A_N = 0 and A_N = 9",
    "mu_min": "weak attractive forces do not significantly alter the minimum coefficient of friction "
              "necessary to induce flocculation",
}
undecided = sweep_table.undecided


def find(points, attraction, mu):
    return next((p for p in points if p["attraction"] == attraction and p["mu_stat"] == mu and p["seeds"]),
                None)


def stats(p):
    return sweep_table.point_stats(p, f"A_N {p['attraction']:g}, mu_stat {p['mu_stat']:g}")


def claim_floc5(points):
    claim = "At mu_stat 5 the suspension flocculates with and without attraction (Fig. 9)"
    ps = [find(points, a, 5.0) for a in (0.0, 9.0)]
    if any(p is None for p in ps):
        return undecided(claim, PAPER["floc5"], "A_N 0 or 9 at mu_stat 5 has no finished runs")
    return {"claim": claim, "paper": PAPER["floc5"], "flocsim": "; ".join(stats(p) for p in ps),
            "agrees": all(bool(p["flocculated"]) for p in ps)}


def claim_higher(points):
    claim = "At mu_stat 5 attraction raises g(0.01L) slightly (Fig. 9)"
    a, b = find(points, 0.0, 5.0), find(points, 9.0, 5.0)
    if a is None or b is None:
        return undecided(claim, PAPER["higher"], "A_N 0 or 9 at mu_stat 5 has no finished runs")
    z = sweep_table.z_of(a, b, "g_001L")
    return {"claim": claim, "paper": PAPER["higher"],
            "flocsim": f"g(0.01L) {a['g_001L']:.2f} at A_N 0, {b['g_001L']:.2f} at A_N 9 (z {z:+.1f})",
            "agrees": bool(b["g_001L"] > a["g_001L"])}


def claim_homog1(points):
    claim = "At mu_stat 1 the suspension stays homogeneous with and without attraction (Fig. 9)"
    ps = [find(points, a, 1.0) for a in (0.0, 9.0)]
    if any(p is None for p in ps):
        return undecided(claim, PAPER["homog1"], "A_N 0 or 9 at mu_stat 1 has no finished runs")
    return {"claim": claim, "paper": PAPER["homog1"], "flocsim": "; ".join(stats(p) for p in ps),
            "agrees": not any(bool(p["flocculated"]) for p in ps)}


def brackets(search):
    """A_N -> that bisection's search.json entry, from fig9_attraction's search.json."""
    if search is None:
        return {}
    return {float(s["values"]["contact.attraction"]): s for s in search.get("searches", [])}


def claim_mu_min(search):
    claim = "Attraction (A_N 9) leaves mu_min where it is without (Sec. 3.5)"
    b = brackets(search)
    if 0.0 not in b or 9.0 not in b:
        return undecided(claim, PAPER["mu_min"], "the bisections (sweeps/fig9_attraction.toml) have not been run")
    if not (b[0.0].get("found") and b[9.0].get("found")):
        def state(s):
            if s.get("found"):
                return f"({s['low']:g}, {s['high']:g}]"
            if s.get("done") is False:
                return f"open, ({s['low']:g}, {s['high']:g}] so far"
            return "no threshold inside the search's ends"
        return undecided(claim, PAPER["mu_min"], f"A_N 0: {state(b[0.0])}; A_N 9: {state(b[9.0])}")
    lo0, hi0, lo9, hi9 = (float(b[0.0]["low"]), float(b[0.0]["high"]), float(b[9.0]["low"]),
                          float(b[9.0]["high"]))
    gap = max(lo9 - hi0, lo0 - hi9)  # <= 0: the brackets overlap or touch
    width = max(hi0 - lo0, hi9 - lo9)
    text = f"mu_min in ({lo0:g}, {hi0:g}] without attraction, ({lo9:g}, {hi9:g}] with A_N 9"
    agrees = True if gap <= 0 else False if gap > width else None
    return {"claim": claim, "paper": PAPER["mu_min"], "flocsim": text, "agrees": agrees}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir", help="the sweep of sweeps/fig9_gr.toml")
    ap.add_argument("--mu-min", help="the sweep of sweeps/fig9_attraction.toml (its search.json)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    sweep, points = sweep_table.study_points(a.sweep_dir, "sweeps/fig9_gr.toml",
                                             ["contact.attraction", "contact.mu_stat"])
    for p in points:
        p["attraction"], p["mu_stat"] = p.pop("contact.attraction"), p.pop("contact.mu_stat")
    points.sort(key=lambda p: (-p["mu_stat"], p["attraction"]))
    search = sweep_table.load_search(a.mu_min)
    sweep_table.plot_g_r(points, os.path.join(a.out, "g_r.png"),
                         "Fig. 9: (5, 75, 20, 0.05, 0.8, 0.7), F 150, a 20, a_A 35",
                         lambda p: f"A_N {p['attraction']:g}, mu_stat {p['mu_stat']:g}",
                         dashed=lambda p: p["attraction"] != 0)
    claims = [claim_floc5(points), claim_higher(points), claim_homog1(points), claim_mu_min(search)]
    sweep_table.write_summary(
        a.out, "fig9", "Fig. 9: weak attraction", sweep, points,
        {"N_seg": 5, "r_p": 75, "nL3": 20, "S_eff": 0.05, "theta_eq": 0.8, "phi_eq": 0.7, "mu_kin": 0,
         "repulsion_F": 150, "decay_a": 20, "attraction_decay_aA": 35, "box_L": 2, "strain": 1500},
        claims, mu_min={f"A_N {k:g}": {kk: s.get(kk) for kk in ("found", "low", "high", "width")}
                        for k, s in brackets(search).items()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
