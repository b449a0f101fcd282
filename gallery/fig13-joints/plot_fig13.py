#!/usr/bin/python3
"""The paper's Fig. 13 and Sec. 3.6 from the sweep sweeps/fig13_joints.toml: fibers with a
preferred bending direction at (N_seg, r_p, nL^3, theta_eq, phi_eq, mu_kin) = (5, 75, 20, 0.6, 0,
0), strain 1500: isotropic ball joints (S_eff 0.05, mu_stat 20), pin joints (A) S_easy 0.05, mu_stat
20, (B) S_easy 0.05, mu_stat infinite (contacts never slide), (C) S_easy 0.01, mu_stat 20, and
anisotropic ball joints with S_hard = 5 S_easy = 0.25 and S_hard = 2 S_easy = 0.1.

  /usr/bin/python3 gallery/fig13-joints/plot_fig13.py runs/fig13_joints --out gallery/fig13-joints

Writes g_r.png (Fig. 13: g(r) of the fiber centres per case) and summary.json (every case, then
the claims); with --render FLOCSIM also last_frame_<case>.png, the last frame of each case's first
run in three views, coloured by floc (`flocsim render --view panel --color floc`). An interim
table (`flocsim sweep collect DIR --partial`) is drawn as far as it goes; the claims of its
missing cases are left undecided. With --carry SUMMARY, a case that has no finished runs in
this sweep folder but has them in SUMMARY (an earlier summary.json, whose runs' folder was lost
with its machine) keeps that point's statistics, marked `carried`; its g(r) is not in the plot
(summary.json keeps no g(r) bins), so --g-r-file names the plot of this folder's cases alone.

The claims' rules, fixed before the runs were made:
- "flocculates" / "homogeneous" (also "relatively homogeneous", "no longer flocculates"): the
  pooled g(0.01L) >= 3 / < 3.
- "less heterogeneous than the isotropic fibers": g over 0.02-0.2 L lower than the isotropic
  case's by more than twice the combined error.
"""
import argparse
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import sweep_table  # noqa: E402

# (name, joint, S_eff (easy), S_hard, mu_stat): the sweep's [[zip]] in order.
CASES = [
    ("isotropic", "ball", 0.05, 0.0, 20.0),
    ("pin (A)", "pin", 0.05, 0.0, 20.0),
    ("pin (B), mu_stat inf", "pin", 0.05, 0.0, math.inf),
    ("pin (C), S_easy 0.01", "pin", 0.01, 0.0, 20.0),
    ("anisotropic ball, S_hard = 5 S_easy", "ball", 0.05, 0.25, 20.0),
    ("anisotropic ball, S_hard = 2 S_easy", "ball", 0.05, 0.1, 20.0),
]
PAPER = {
    "iso": "the isotropic fibers ... flocculate strongly at the same conditions",
    "A": "The anisotropically bending fibers (A), result in a relatively homogeneous suspension at "
         "steady state",
    "B": "Increasing the coefficient of friction for the anisotropic fibers to infinity (B) results in "
         "a flocculated suspension",
    "B_less": "although it is less heterogeneous than the equivalent suspension of isotropic fibers "
              "with mu_stat = 20",
    "C": "Decreasing the effective stiffness in the bending direction also results in a homogeneous "
         "distribution of fibers (C)",
    "aniso": "If the pin joints are replaced by anisotropic ball and socket joints with (S_eff)_hard = "
             "5 (S_eff)_easy = 0.25 or (S_eff)_hard = 2 (S_eff)_easy = 0.1 ... the suspension no "
             "longer flocculates",
}
undecided = sweep_table.undecided


def case_of(p):
    for name, joint, s_easy, s_hard, mu in CASES:
        if (p["fiber.joint"] == joint and p["fiber.stiffness"] == s_easy and
                p["fiber.stiffness_hard"] == s_hard and p["contact.mu_stat"] == mu):
            return name
    return None


def find(points, name):
    return next((p for p in points if p["case"] == name and p["seeds"]), None)


def stats(p):
    return sweep_table.point_stats(p, p["case"])


def verdict_claim(points, names, claim, paper, flocculated):
    ps = [find(points, n) for n in names]
    if any(p is None for p in ps):
        return undecided(claim, paper, " or ".join(names) + " has no finished runs")
    return {"claim": claim, "paper": paper, "flocsim": "; ".join(stats(p) for p in ps),
            "agrees": all(bool(p["flocculated"]) == flocculated for p in ps)}


def claim_less(points):
    claim = "Pin joints at mu_stat inf (B) are less heterogeneous than isotropic fibers at mu_stat 20 (Fig. 13)"
    iso, b = find(points, "isotropic"), find(points, "pin (B), mu_stat inf")
    if iso is None or b is None:
        return undecided(claim, PAPER["B_less"], "the isotropic case or (B) has no finished runs")
    z = sweep_table.z_of(iso, b, "g_002_02L")
    return {"claim": claim, "paper": PAPER["B_less"],
            "flocsim": f"{stats(iso)}; {stats(b)}; difference of g(0.02-0.2 L) z {z:+.1f}",
            "agrees": bool(z < -2)}


def claims_of(points):
    return [
        verdict_claim(points, ["isotropic"], "Isotropic fibers flocculate (Fig. 13)", PAPER["iso"], True),
        verdict_claim(points, ["pin (A)"], "Pin joints at mu_stat 20 (A) stay homogeneous (Fig. 13)",
                      PAPER["A"], False),
        verdict_claim(points, ["pin (B), mu_stat inf"], "Pin joints at mu_stat inf (B) flocculate (Fig. 13)",
                      PAPER["B"], True),
        claim_less(points),
        verdict_claim(points, ["pin (C), S_easy 0.01"], "Pin joints with S_easy 0.01 (C) stay homogeneous "
                      "(Fig. 13)", PAPER["C"], False),
        verdict_claim(points, ["anisotropic ball, S_hard = 5 S_easy", "anisotropic ball, S_hard = 2 S_easy"],
                      "Anisotropic ball joints (S_hard 0.25 and 0.1, S_easy 0.05) do not flocculate (Sec. 3.6)",
                      PAPER["aniso"], False),
    ]


def render_last_frames(flocsim, sweep_dir, points, out):
    """last_frame_<case>.png: the last frame of each case's first kept run, in three views."""
    for p in points:
        runs = p["runs"]  # the point's kept runs (sweep_table.study_points)
        if not runs or p["case"] is None:
            continue
        slug = re.sub(r"[^a-z0-9]+", "_", p["case"].lower()).strip("_")
        with tempfile.TemporaryDirectory(dir=out) as frames:
            subprocess.run([flocsim, "render", os.path.join(sweep_dir, "runs", runs[0], "run.h5"),
                            "--frames", "last", "--view", "panel", "--color", "floc", "--size", "400x400",
                            "--out", frames], check=True, stdout=subprocess.DEVNULL)
            (png,) = glob.glob(os.path.join(frames, "*.png"))
            shutil.move(png, os.path.join(out, f"last_frame_{slug}.png"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir", help="the sweep of sweeps/fig13_joints.toml")
    ap.add_argument("--out", required=True)
    ap.add_argument("--render", metavar="FLOCSIM", help="also draw each case's last frame with this flocsim")
    ap.add_argument("--carry", metavar="SUMMARY",
                    help="keep the finished cases of this earlier summary.json that this folder lacks")
    ap.add_argument("--g-r-file", default="g_r.png", help="file name of the g(r) plot in --out")
    a = ap.parse_args()
    carried = []
    if a.carry:
        with open(a.carry) as f:
            carried = [dict(p, carried=True) for p in json.load(f)["points"] if p.get("seeds")]
    os.makedirs(a.out, exist_ok=True)
    sweep, points = sweep_table.study_points(
        a.sweep_dir, "sweeps/fig13_joints.toml",
        ["fiber.joint", "fiber.stiffness", "fiber.stiffness_hard", "contact.mu_stat"])
    for p in points:
        p["case"] = case_of(p)
    have = {p["case"] for p in points if p["seeds"]}
    points = [p for p in points if p["seeds"] or p["case"] not in {c["case"] for c in carried}]
    points += [c for c in carried if c["case"] not in have]
    kept = {p["point"] for p in points if p["seeds"]}
    sweep["missing_points"] = [m for m in sweep.get("missing_points", []) if m not in kept]
    order = {c[0]: k for k, c in enumerate(CASES)}
    points.sort(key=lambda p: order.get(p["case"], len(CASES)))
    sweep_table.plot_g_r([p for p in points if "g_r" in p], os.path.join(a.out, a.g_r_file),
                         "Fig. 13: (N_seg, r_p, nL^3, theta_eq, phi_eq, mu_kin) = (5, 75, 20, 0.6, 0, 0)",
                         lambda p: p["case"], dashed=lambda p: p["fiber.joint"] != "pin")
    if a.render:
        render_last_frames(a.render, a.sweep_dir, [p for p in points if not p.get("carried")], a.out)
    claims = claims_of(points)
    sweep_table.write_summary(
        a.out, "fig13", "Fig. 13: anisotropic bending", sweep, points,
        {"N_seg": 5, "r_p": 75, "nL3": 20, "theta_eq": 0.6, "phi_eq": 0, "mu_kin": 0, "box_L": 2,
         "strain": 1500}, claims)
    return 0


if __name__ == "__main__":
    sys.exit(main())
