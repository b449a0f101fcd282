#!/usr/bin/python3
"""The claims of the Fig. 6, Fig. 7 and Fig. 8 studies (gallery/fig6-stiffness/plot_fig6.py,
gallery/fig7-curvature/plot_fig7.py, gallery/fig8-kinetic/plot_fig8.py) on planted results whose answer is known: each claim must
agree where the planted result has the paper's trend, disagree where it has the opposite one, and
stay undecided (None) where the result cannot test it.

Usage: study_claims_test.py SOURCE_DIR
"""
import importlib.util
import os
import sys

source = sys.argv[1]
sys.path.insert(0, os.path.join(source, "gallery"))


def load(name, path):
    spec = importlib.util.spec_from_file_location(name, os.path.join(source, path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


fig6 = load("plot_fig6", "gallery/fig6-stiffness/plot_fig6.py")
fig7 = load("plot_fig7", "gallery/fig7-curvature/plot_fig7.py")
fig8 = load("plot_fig8", "gallery/fig8-kinetic/plot_fig8.py")
problems = []


def expect(label, claim, agrees):
    if claim["agrees"] is not agrees:
        problems.append(f"{label}: agrees = {claim['agrees']}, expected {agrees} ({claim['flocsim']})")


def search(stiffness, kind, low=None, high=None, ends=(5.0, 45.0)):
    """One planted bisection of plot_fig6's search.json: its first round (the ends) and result."""
    if kind == "bracket":
        rounds = [[{"value": ends[0], "point": "a", "flocculated": False},
                   {"value": ends[1], "point": "b", "flocculated": True}]]
        return {"values": {"fiber.stiffness": stiffness}, "found": True, "low": low, "high": high,
                "rounds": rounds}
    floc = kind == "below"
    return {"values": {"fiber.stiffness": stiffness}, "found": False,
            "rounds": [[{"value": ends[0], "point": "a", "flocculated": floc},
                        {"value": ends[1], "point": "b", "flocculated": floc}]]}


def fig6_case(*searches):
    return fig6.thresholds({"key": "suspension.concentration", "searches": list(searches)})


# Fig. 6: the paper's shape (rising, none at 1/S_eff 1000), a falling one, and flocs at 1000.
paper = fig6_case(search(0.1, "bracket", 5, 10), search(0.01, "bracket", 15, 20), search(0.001, "none"))
expect("fig6 rising", fig6.claim_rises(paper), True)
expect("fig6 none above 500", fig6.claim_none(paper), True)
falling = fig6_case(search(0.1, "bracket", 25, 30), search(0.01, "bracket", 5, 10), search(0.001, "none"))
expect("fig6 falling", fig6.claim_rises(falling), False)
soft_flocs = fig6_case(search(0.1, "bracket", 5, 10), search(0.001, "bracket", 30, 35))
expect("fig6 flocs at 1000: rising", fig6.claim_rises(soft_flocs), True)
expect("fig6 flocs at 1000", fig6.claim_none(soft_flocs), False)
stiff_below = fig6_case(search(0.1, "below"), search(0.01, "bracket", 10, 15))
expect("fig6 a bound below the lowest end, then a bracket", fig6.claim_rises(stiff_below), True)
expect("fig6 nothing at 1/S_eff >= 500", fig6.claim_none(stiff_below), None)
if [t["kind"] for t in paper] != ["bracket", "bracket", "none"] or paper[2]["homogeneous_at"] != 45.0:
    problems.append(f"fig6 thresholds: {paper}")


def point(curvature, nL3, flocculated, n_c=1.0, n_c_error=0.1, segments=5):
    return {"b_over_R_U": curvature, "theta_eq": 0.0 if curvature == 0 else 0.5, "nL3": nL3,
            "flocculated": flocculated, "g_001L": 4.0 if flocculated else 1.0, "g_001L_error": 0.5,
            "n_c": n_c, "n_c_error": n_c_error, "segments": segments}


# Fig. 7(a): flocs from a lower nL^3 as the curvature rises, none for straight fibers.
paper_map = [point(0, 20, False), point(0, 30, False), point(0.013, 20, False), point(0.013, 30, True),
             point(0.027, 20, True), point(0.027, 30, True)]
expect("fig7 map", fig7.claim_map(paper_map), True)
expect("fig7 straight", fig7.claim_straight(paper_map), True)
reversed_map = [point(0, 30, False), point(0.013, 20, True), point(0.027, 20, False), point(0.027, 30, True)]
expect("fig7 map, later curvature flocculates only higher", fig7.claim_map(reversed_map), False)
expect("fig7 straight flocculates", fig7.claim_straight([point(0, 30, True)]), False)
expect("fig7 map, nothing flocculates", fig7.claim_map([point(0, 20, False), point(0.02, 20, False)]), None)

# Fig. 7(b): <n_c>_ss rising beyond its errors, and flat within them.
rising = [point(0, 20, False, 1.0), point(0.013, 20, False, 1.5), point(0.027, 20, True, 4.0)]
expect("fig7 n_c rising", fig7.claim_n_c(rising), True)
flat = [point(0, 20, False, 1.0, 0.2), point(0.013, 20, False, 1.1, 0.2), point(0.027, 20, False, 1.2, 0.2)]
expect("fig7 n_c flat within errors", fig7.claim_n_c(flat), False)
dip = [point(0, 20, False, 1.0), point(0.013, 20, False, 3.0), point(0.02, 20, False, 2.0),
       point(0.027, 20, True, 4.0)]
expect("fig7 n_c with a significant fall", fig7.claim_n_c(dip), False)

# Fig. 7(b): N_seg 3 still homogeneous where N_seg 5 first flocculates.
five = [point(0.013, 20, False), point(0.02, 20, True), point(0.027, 20, True)]
three_later = [point(0.012, 20, False, segments=3), point(0.018, 20, False, segments=3),
               point(0.025, 20, True, segments=3)]
expect("fig7 N_seg 3 onset brackets overlap", fig7.claim_segments(five, three_later), None)
three_beyond = [point(0.012, 20, False, segments=3), point(0.021, 20, False, segments=3),
                point(0.027, 20, True, segments=3)]
expect("fig7 N_seg 3 later", fig7.claim_segments(five, three_beyond), True)
expect("fig7 N_seg 3 never", fig7.claim_segments(five, three_beyond[:2]), True)
three_earlier = [point(0.012, 20, True, segments=3), point(0.025, 20, True, segments=3)]
expect("fig7 N_seg 3 earlier", fig7.claim_segments(five, three_earlier), False)
expect("fig7 no N_seg 3 sweep", fig7.claim_segments(five, []), None)

# Fig. 8: the planted points of the five (mu_stat, mu_kin) pairs.
def pair(mu_stat, mu_kin, flocculated, g_band, n_c, error=0.1, seeds=2, failed=()):
    return {"mu_stat": mu_stat, "mu_kin": mu_kin, "flocculated": flocculated,
            "g_001L": 9.0 if flocculated else 1.0, "g_001L_error": 1.0, "g_002_02L": g_band,
            "g_002_02L_error": error, "n_c": n_c, "n_c_error": error, "seeds": seeds,
            "runs_failed": [{"run": f, "reason": "a joint opened", "strain_reached": 3.0} for f in failed]}


paper8 = [pair(20, 0, True, 4.0, 6.0), pair(20, 20, True, 3.9, 6.1), pair(1, 0, False, 1.1, 2.0),
          pair(1, 1, False, 1.1, 2.1), pair(20, 200, False, 1.5, 3.0)]
expect("fig8 floc at (20, 0)", fig8.claim_floc(paper8), True)
expect("fig8 (20, 20) like (20, 0)", fig8.claim_little(paper8), True)
expect("fig8 (1, 1) homogeneous", fig8.claim_incipient(paper8), True)
expect("fig8 (20, 200) less heterogeneous", fig8.claim_inhibits(paper8), True)
moved = [pair(20, 0, True, 4.0, 6.0), pair(20, 20, True, 3.0, 6.0)]
expect("fig8 (20, 20) beyond twice its error", fig8.claim_little(moved), False)
contacts_moved = [pair(20, 0, True, 4.0, 6.0), pair(20, 20, True, 4.0, 5.5)]
expect("fig8 (20, 20) with <n_c> moved", fig8.claim_little(contacts_moved), False)
homogeneous_at_20 = [pair(20, 0, False, 1.2, 3.0)]
expect("fig8 no floc at (20, 0)", fig8.claim_floc(homogeneous_at_20), False)
expect("fig8 (1, 1) flocculates",
       fig8.claim_incipient([pair(1, 0, False, 1.1, 2.0), pair(1, 1, True, 3.5, 5.0)]), False)
expect("fig8 (20, 200) as heterogeneous",
       fig8.claim_inhibits([pair(20, 0, True, 4.0, 6.0), pair(20, 200, True, 3.95, 6.0)]), False)
stopped = [pair(20, 0, True, 4.0, 6.0), pair(20, 200, None, None, None, seeds=0, failed=("r1", "r2"))]
claim = fig8.claim_inhibits(stopped)
expect("fig8 (20, 200) stopped by the engine", claim, None)
if "a joint opened" not in claim["flocsim"]:
    problems.append(f"fig8 stopped runs not reported: {claim['flocsim']}")
expect("fig8 (20, 0) missing", fig8.claim_little([pair(20, 20, True, 4.0, 6.0)]), None)


def bisection(found, low=None, high=None, ends=(False, True), done=True):
    rounds = [[{"value": 0.0, "point": "a", "flocculated": ends[0]},
               {"value": 40.0, "point": "b", "flocculated": ends[1]}]]
    if found:
        return {"found": True, "low": low, "high": high, "rounds": rounds}
    if done:
        return {"found": False, "rounds": rounds}
    return {"done": False, "low": low, "high": high, "rounds": rounds}


expect("fig8 mu_min in (8.75, 10]", fig8.claim_mu_min(bisection(True, 8.75, 10.0)), True)
expect("fig8 mu_min in (2.5, 5]", fig8.claim_mu_min(bisection(True, 2.5, 5.0)), False)
expect("fig8 mu_min in (20, 22.5]", fig8.claim_mu_min(bisection(True, 20.0, 22.5)), False)
expect("fig8 mu_min bisection open", fig8.claim_mu_min(bisection(False, 5.0, 20.0, done=False)), None)
expect("fig8 mu_min: homogeneous at both ends",
       fig8.claim_mu_min(bisection(False, ends=(False, False))), False)
expect("fig8 mu_min not run", fig8.claim_mu_min(None), None)

if problems:
    print("study_claims_test: FAIL:\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print("study_claims_test: passed")
