#!/usr/bin/python3
"""The paper's Fig. 8 and Sec. 3.4 from two sweeps: g(r) at steady state for five pairs
(mu_stat, mu_kin) of the fibers (N_seg, r_p, nL^3, S_eff, theta_eq, phi_eq) = (5, 75, 20, 0.05,
0.6, 0) (sweeps/fig8_kinetic.toml), and mu_min at mu_kin = 0 for the same fibers, a bisection on
mu_stat (sweeps/fig8_mu_min.toml).

  /usr/bin/python3 gallery/fig8-kinetic/plot_fig8.py runs/fig8_kinetic \\
      --mu-min runs/fig8_mu_min --out gallery/fig8-kinetic

Writes g_r.png (Fig. 8: g(r) of the fiber centres per pair, the threshold g = 3 at r = 0.01 L
marked), n_c.png (<n_c> against strain, every run) and summary.json (every point, then the
claims). Without --mu-min, or while its bisection is open, the mu_min claim is left undecided.
An unfinished sweep's interim table (`flocsim sweep collect DIR --partial`) is drawn as far as
it goes, its missing points listed in summary.json and their claims left undecided.

Errors: g(0.01L) and g over 0.02-0.2 L as `flocsim analyze` pools them over a point's runs;
<n_c> per point as gallery/sweep_table.py takes it (the larger of the runs' blocking errors
combined and their spread). Runs the engine stopped (a joint opened: run.json "failed") are
left out of their point's statistics and listed with the reason.

The claims' rules, fixed before the runs were made:
- "flocculates": the pooled g(0.01L) >= 3 (the paper's criterion).
- "changes little": the same verdict, and g over 0.02-0.2 L and <n_c> each within twice their
  combined error.
- "less heterogeneous": g over 0.02-0.2 L lower by more than twice the combined error, or
  homogeneous where the reference flocculates. (20, 200) is judged with Eq. 7 as written where
  its runs go through; where the engine stops them (a joint opens: kinetic forces above the
  holding force have no sliding solution, README.md, Friction), with the law's stable form
  contact.kinetic_law = "no_reversal", and the claim says so.
- "mu_min ~ 10": the bisection's bracket (low, high] meets [10/1.5, 10 x 1.5].
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import sweep_table  # noqa: E402

# The paper's Fig. 8 pairs with the sliding law of each, and (20, 200) again with the law's stable
# form, at the scenes' step and at half of it (sweeps/fig8_kinetic.toml).
PAIRS = [(20.0, 0.0, "eq7"), (20.0, 20.0, "eq7"), (1.0, 0.0, "eq7"), (1.0, 1.0, "eq7"),
         (20.0, 200.0, "eq7"), (20.0, 200.0, "no_reversal")]
SCENE_DT = 1e-3  # gammadot dt of scenes/fig3a.toml, where the sweep does not vary run.dt
PAPER = {
    "floc": "the pair distribution function for a simulation with mu_stat = 20 and mu_kin = 0 "
            "exhibits a flocculated structure (g(r = 0.01L) ~ 9)",
    "little": "Adding sliding friction does not substantially influence the structure, as "
              "illustrated by the similar pair distribution function for mu_stat = 20 and mu_kin = 20",
    "incipient": "The addition of kinetic friction with mu_kin = mu_stat = 1 is not sufficient to "
                 "cause the suspension to flocculate",
    "inhibits": "the pair distribution function for mu_stat = 20 and mu_kin = 200 characterizes a "
                "structure less heterogenous than that obtained for mu_stat = 20 and mu_kin = 0",
    "mu_min": "In the absence of kinetic friction (mu_kin = 0), flocculation only occurs for "
              "mu_stat >= mu_min ~ 10",
}
MU_MIN_PAPER = 10.0
MU_MIN_FACTOR = 1.5  # "~ 10": a bracket that meets [10 / 1.5, 10 x 1.5] agrees


def find(points, mu_stat, mu_kin, law="eq7"):
    """The point of (mu_stat, mu_kin, law) with statistics, at the largest step that has them, or
    None (missing, or every run stopped)."""
    return next((p for p in points_of(points, mu_stat, mu_kin, law) if p["seeds"]), None)


def points_of(points, mu_stat, mu_kin, law="eq7"):
    """Every point of (mu_stat, mu_kin, law), the largest step first."""
    found = [p for p in points if p["mu_stat"] == mu_stat and p["mu_kin"] == mu_kin and p["law"] == law]
    return sorted(found, key=lambda p: -p.get("dt", SCENE_DT))


def point_of(points, mu_stat, mu_kin, law="eq7"):
    found = points_of(points, mu_stat, mu_kin, law)
    return found[0] if found else None


def label(p):
    law = "" if p["law"] == "eq7" else f", {p['law']}"
    dt = "" if p.get("dt", SCENE_DT) == SCENE_DT else f", gammadot dt {p['dt']:g}"
    return f"(mu_stat, mu_kin) = ({p['mu_stat']:g}, {p['mu_kin']:g}{law}{dt})"


def stats(p):
    return sweep_table.point_stats(p, label(p))


def stopped(points, mu_stat, mu_kin, law="eq7"):
    return "".join(sweep_table.stopped_runs(p) for p in points_of(points, mu_stat, mu_kin, law))


undecided = sweep_table.undecided
z_of = sweep_table.z_of


def claim_floc(points):
    claim = "mu_stat 20, mu_kin 0 flocculates (Fig. 8)"
    p = find(points, 20.0, 0.0)
    if p is None:
        return undecided(claim, PAPER["floc"], "no finished runs at (20, 0)" + stopped(points, 20.0, 0.0))
    return {"claim": claim, "paper": PAPER["floc"], "flocsim": stats(p), "agrees": bool(p["flocculated"])}


def claim_little(points):
    claim = "Kinetic friction mu_kin = mu_stat = 20 leaves the structure as it is at mu_kin = 0 (Fig. 8)"
    a, b = find(points, 20.0, 0.0), find(points, 20.0, 20.0)
    if a is None or b is None:
        return undecided(claim, PAPER["little"], "(20, 0) or (20, 20) has no finished runs" +
                         stopped(points, 20.0, 20.0))
    z_g, z_n = z_of(a, b, "g_002_02L"), z_of(a, b, "n_c")
    text = (f"{stats(a)}; {stats(b)}; difference of g(0.02-0.2 L) z {z_g:+.1f}, of <n_c> z {z_n:+.1f}")
    return {"claim": claim, "paper": PAPER["little"], "flocsim": text,
            "agrees": bool(a["flocculated"] == b["flocculated"] and abs(z_g) <= 2 and abs(z_n) <= 2)}


def claim_incipient(points):
    claim = "At mu_stat 1 (below mu_min) kinetic friction mu_kin = 1 does not make flocs (Fig. 8)"
    a, b = find(points, 1.0, 0.0), find(points, 1.0, 1.0)
    if b is None:
        return undecided(claim, PAPER["incipient"], "(1, 1) has no finished runs" + stopped(points, 1.0, 1.0))
    text = stats(b) + (f"; {stats(a)}" if a is not None else "")
    # The claim is about (1, 1); (1, 0) homogeneous too shows that mu_stat 1 is below mu_min.
    return {"claim": claim, "paper": PAPER["incipient"], "flocsim": text,
            "agrees": bool(not b["flocculated"] and (a is None or not a["flocculated"]))}


def claim_inhibits(points):
    """(20, 200) against (20, 0): with Eq. 7 as written where its runs go through, else with its
    stable form ("no_reversal"), saying why."""
    claim = "mu_kin 200 >> mu_stat 20 makes the suspension less heterogeneous than mu_kin 0 (Fig. 8)"
    a = find(points, 20.0, 0.0)
    b = find(points, 20.0, 200.0)
    why = ""
    if b is None:
        why = "Eq. 7 as written: no run went through" + stopped(points, 20.0, 200.0)
        b = find(points, 20.0, 200.0, "no_reversal")
        if b is None:
            why += ("; with contact.kinetic_law = \"no_reversal\" (contacts slide only above "
                    "max(mu_stat, mu_kin) |F_N|): no run went through" +
                    stopped(points, 20.0, 200.0, "no_reversal"))
        else:
            why += ("; with its stable form (contact.kinetic_law = \"no_reversal\": a contact that "
                    "its kinetic force would hold stays stuck, so contacts slide only above "
                    "max(mu_stat, mu_kin) |F_N| = 200 |F_N|)")
            if b.get("dt", SCENE_DT) != SCENE_DT:
                why += f" at gammadot dt {b['dt']:g}" + "".join(
                    f", the scenes' step {p.get('dt', SCENE_DT):g} having stopped{sweep_table.stopped_runs(p)}"
                    for p in points_of(points, 20.0, 200.0, "no_reversal")
                    if p.get("dt", SCENE_DT) > b["dt"])
    if a is None or b is None:
        return undecided(claim, PAPER["inhibits"], "(20, 0) or (20, 200) has no finished runs" +
                         (f" ({why})" if why else ""))
    z_g = z_of(a, b, "g_002_02L")
    text = (f"{why + ': ' if why else ''}{stats(a)}; {stats(b)}; difference of g(0.02-0.2 L) z {z_g:+.1f}")
    return {"claim": claim, "paper": PAPER["inhibits"], "flocsim": text,
            "agrees": bool(z_g < -2 or (a["flocculated"] and not b["flocculated"]))}


def claim_mu_min(search):
    return sweep_table.bisection_claim(
        f"mu_min at mu_kin = 0 is ~ {MU_MIN_PAPER:g} for these fibers (Sec. 3.4)", PAPER["mu_min"],
        search, MU_MIN_PAPER, MU_MIN_FACTOR)


def load_points(sweep_dir):
    sweep, points = sweep_table.study_points(sweep_dir, "sweeps/fig8_kinetic.toml",
                                             ["contact.mu_stat", "contact.mu_kin", "contact.kinetic_law",
                                              "run.dt"])
    for p in points:
        p["mu_stat"], p["mu_kin"] = p.pop("contact.mu_stat"), p.pop("contact.mu_kin")
        p["law"] = p.pop("contact.kinetic_law") or "eq7"  # the default law where not varied
        p["dt"] = p.pop("run.dt") or SCENE_DT
    order = {pair: k for k, pair in enumerate(PAIRS)}
    points.sort(key=lambda p: (order.get((p["mu_stat"], p["mu_kin"], p["law"]), len(PAIRS)), -p["dt"]))
    return sweep, points


def plot_n_c(sweep_dir, points, path):
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, p in enumerate(points):
        for j, run in enumerate(p["runs"]):
            with h5py.File(os.path.join(sweep_dir, "runs", run, "run.h5"), "r") as f:
                t = np.asarray(f["observables/contacts_per_fiber/time"])
                n_c = np.asarray(f["observables/contacts_per_fiber/value"])
            ax.plot(t, n_c, color=colours[k % len(colours)], lw=0.8,
                    label=label(p) if j == 0 else None)
    ax.set_xlabel("strain")
    ax.set_ylabel("<n_c> (segment pairs per fiber)")
    ax.legend(fontsize=7.5)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir", help="the sweep of sweeps/fig8_kinetic.toml")
    ap.add_argument("--mu-min", help="the sweep of sweeps/fig8_mu_min.toml (its search.json)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    sweep, points = load_points(a.sweep_dir)
    search = sweep_table.load_search(a.mu_min)
    sweep_table.plot_g_r(points, os.path.join(a.out, "g_r.png"),
                         "Fig. 8: (N_seg, r_p, nL^3, S_eff, theta_eq, phi_eq) = (5, 75, 20, 0.05, 0.6, 0)", label)
    plot_n_c(a.sweep_dir, points, os.path.join(a.out, "n_c.png"))
    claims = [claim_floc(points), claim_little(points), claim_incipient(points),
              claim_inhibits(points), claim_mu_min(search)]
    sweep_table.write_summary(
        a.out, "fig8", "Fig. 8: kinetic friction", sweep, points,
        {"N_seg": 5, "r_p": 75, "nL3": 20, "S_eff": 0.05, "theta_eq": 0.6, "phi_eq": 0, "box_L": 2,
         "strain": 1500}, claims,
        mu_min=None if search is None else {k: search.get(k) for k in ("found", "low", "high", "width")})
    return 0


if __name__ == "__main__":
    sys.exit(main())
