#!/usr/bin/python3
"""The claims of the gallery's sweep studies (gallery/fig6-stiffness/plot_fig6.py,
gallery/fig7-curvature/plot_fig7.py, gallery/fig8-kinetic/plot_fig8.py,
gallery/mu-range/plot_mu_range.py, gallery/fig9-attraction/plot_fig9.py,
gallery/fig13-joints/plot_fig13.py) on planted results whose answer is known: each claim must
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
mu_range = load("plot_mu_range", "gallery/mu-range/plot_mu_range.py")
fig9 = load("plot_fig9", "gallery/fig9-attraction/plot_fig9.py")
fig13 = load("plot_fig13", "gallery/fig13-joints/plot_fig13.py")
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
def pair(mu_stat, mu_kin, flocculated, g_band, n_c, error=0.1, seeds=2, failed=(), law="eq7"):
    return {"mu_stat": mu_stat, "mu_kin": mu_kin, "law": law, "flocculated": flocculated,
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
# Eq. 7 stopped at (20, 200): judged with the stable form, and said so.
for stable, verdict in ((pair(20, 200, False, 1.5, 3.0, law="no_reversal"), True),
                        (pair(20, 200, True, 4.2, 6.5, law="no_reversal"), False)):
    claim = fig8.claim_inhibits(stopped + [stable])
    expect(f"fig8 (20, 200) by no_reversal, {verdict}", claim, verdict)
    if "no_reversal" not in claim["flocsim"] or "a joint opened" not in claim["flocsim"]:
        problems.append(f"fig8 the stable form's use not said: {claim['flocsim']}")
# Both laws stopped at (20, 200): undecided, and both stops named.
both = stopped + [pair(20, 200, None, None, None, seeds=0, failed=("r3",), law="no_reversal")]
claim = fig8.claim_inhibits(both)
expect("fig8 (20, 200) stopped under both laws", claim, None)
if "no_reversal" not in claim["flocsim"] or "r3" not in claim["flocsim"]:
    problems.append(f"fig8 the stable form's stopped runs not reported: {claim['flocsim']}")
# The stable form stopped at the scenes' step and went through at half of it: judged there, and
# said so with the stops.
half = dict(pair(20, 200, False, 1.5, 3.0, law="no_reversal"), dt=5e-4)
claim = fig8.claim_inhibits(both + [half])
expect("fig8 (20, 200) by no_reversal at half the step", claim, True)
if "gammadot dt 0.0005" not in claim["flocsim"] or "r3" not in claim["flocsim"]:
    problems.append(f"fig8 the smaller step or the stops at the larger not said: {claim['flocsim']}")
# Where Eq. 7 went through, it is the one judged.
expect("fig8 (20, 200) by eq7 before no_reversal",
       fig8.claim_inhibits([pair(20, 0, True, 4.0, 6.0), pair(20, 200, True, 4.0, 6.0),
                            pair(20, 200, False, 1.5, 3.0, law="no_reversal")]), False)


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


def stat_point(flocculated, g_band, n_c, g=None, error=0.1, seeds=2, **values):
    p = {"flocculated": flocculated, "g_001L": g if g is not None else (9.0 if flocculated else 1.0),
         "g_001L_error": 1.0, "g_002_02L": g_band, "g_002_02L_error": error, "n_c": n_c,
         "n_c_error": error, "seeds": seeds, "runs_failed": []}
    p.update(values)
    return p


# Sec. 3.2: homogeneous at 0, heterogeneity rising from 5 to 10, flat from 10 on.
mu = lambda m, *a, **k: stat_point(*a, mu_stat=m, **k)  # noqa: E731
paper_mu = [mu(0, False, 1.0, 0.5), mu(5, True, 2.0, 4.0), mu(10, True, 3.0, 6.0),
            mu(20, True, 3.1, 6.1, g=9.5), mu(40, True, 3.0, 6.0, g=9.2)]
expect("mu-range zero", mu_range.claim_zero(paper_mu), True)
expect("mu-range rises", mu_range.claim_rises(paper_mu), True)
expect("mu-range flat from 10", mu_range.claim_mu_max(paper_mu), True)
expect("mu-range flocs without friction", mu_range.claim_zero([mu(0, True, 3.0, 6.0)]), False)
expect("mu-range saturated at 5",
       mu_range.claim_rises([mu(5, True, 3.0, 6.0), mu(10, True, 3.05, 6.0)]), False)
still_rising = [mu(10, True, 3.0, 6.0), mu(20, True, 3.5, 7.0), mu(40, True, 4.0, 8.0)]
expect("mu-range still rising above 10", mu_range.claim_mu_max(still_rising), False)
expect("mu-range 40 missing", mu_range.claim_mu_max(paper_mu[:4]), None)
expect("mu-range mu_min ~ 5", mu_range.claim_mu_min(bisection(True, 4.375, 5.0)), True)
expect("mu-range mu_min 12", mu_range.claim_mu_min(bisection(True, 11.25, 12.5)), False)

# Fig. 9: both flocculate at 5 (attraction a little higher), both homogeneous at 1.
att = lambda a, m, *r, **k: stat_point(*r, attraction=a, mu_stat=m, **k)  # noqa: E731
paper9 = [att(0, 5, True, 3.0, 6.0, g=6.0), att(9, 5, True, 3.2, 6.3, g=8.0),
          att(0, 1, False, 1.0, 2.0), att(9, 1, False, 1.1, 2.5)]
expect("fig9 both flocculate at 5", fig9.claim_floc5(paper9), True)
expect("fig9 attraction higher at 5", fig9.claim_higher(paper9), True)
expect("fig9 both homogeneous at 1", fig9.claim_homog1(paper9), True)
expect("fig9 only attraction flocculates at 5",
       fig9.claim_floc5([att(0, 5, False, 1.2, 3.0), att(9, 5, True, 3.0, 6.0)]), False)
expect("fig9 attraction lower at 5",
       fig9.claim_higher([att(0, 5, True, 3.0, 6.0, g=8.0), att(9, 5, True, 3.0, 6.0, g=6.0)]), False)
expect("fig9 attraction flocculates at 1",
       fig9.claim_homog1([att(0, 1, False, 1.0, 2.0), att(9, 1, True, 3.0, 5.0)]), False)
expect("fig9 mu = 1 missing", fig9.claim_homog1(paper9[:2]), None)


def two_bisections(b0, b9):
    entries = []
    for a, b in ((0, b0), (9, b9)):
        b = dict(b)
        b["values"] = {"contact.attraction": a}
        entries.append(b)
    return {"key": "contact.mu_stat", "searches": entries}


expect("fig9 mu_min brackets overlap",
       fig9.claim_mu_min(two_bisections(bisection(True, 4.375, 5.0), bisection(True, 3.75, 4.375))), True)
expect("fig9 mu_min moved far",
       fig9.claim_mu_min(two_bisections(bisection(True, 4.375, 5.0), bisection(True, 1.25, 1.875))), False)
expect("fig9 mu_min apart by less than a bracket",
       fig9.claim_mu_min(two_bisections(bisection(True, 4.375, 5.0), bisection(True, 5.5, 6.0))), None)
expect("fig9 mu_min open",
       fig9.claim_mu_min(two_bisections(bisection(True, 4.375, 5.0), bisection(False, 2.5, 5.0, done=False))), None)
expect("fig9 mu_min not run", fig9.claim_mu_min(None), None)

# Fig. 13: the paper's verdicts, and each case against them.
case = lambda name, *a, **k: stat_point(*a, case=name, **k)  # noqa: E731
paper13 = [case("isotropic", True, 4.0, 7.0), case("pin (A)", False, 1.2, 3.0),
           case("pin (B), mu_stat inf", True, 3.0, 6.0), case("pin (C), S_easy 0.01", False, 1.1, 2.0),
           case("anisotropic ball, S_hard = 5 S_easy", False, 1.3, 3.0),
           case("anisotropic ball, S_hard = 2 S_easy", False, 1.2, 3.0)]
if [c["agrees"] for c in fig13.claims_of(paper13)] != [True] * 6:
    problems.append(f"fig13 paper's verdicts: {[c['agrees'] for c in fig13.claims_of(paper13)]}")
b_as_iso = list(paper13)
b_as_iso[2] = case("pin (B), mu_stat inf", True, 3.95, 7.0)
if fig13.claims_of(b_as_iso)[3]["agrees"] is not False:
    problems.append("fig13 (B) as heterogeneous as isotropic: not a disagreement")
aniso_flocs = list(paper13)
aniso_flocs[5] = case("anisotropic ball, S_hard = 2 S_easy", True, 3.0, 6.0)
if fig13.claims_of(aniso_flocs)[5]["agrees"] is not False:
    problems.append("fig13 an anisotropic ball case flocculates: not a disagreement")
if fig13.claims_of(paper13[:1])[1]["agrees"] is not None:
    problems.append("fig13 (A) missing: not undecided")
for p, name in (({"fiber.joint": "pin", "fiber.stiffness": 0.05, "fiber.stiffness_hard": 0.0,
                  "contact.mu_stat": float("inf")}, "pin (B), mu_stat inf"),
                ({"fiber.joint": "ball", "fiber.stiffness": 0.05, "fiber.stiffness_hard": 0.1,
                  "contact.mu_stat": 20.0}, "anisotropic ball, S_hard = 2 S_easy")):
    if fig13.case_of(p) != name:
        problems.append(f"fig13 case of {p}: {fig13.case_of(p)}, expected {name}")

if problems:
    print("study_claims_test: FAIL:\n  " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print("study_claims_test: passed")
