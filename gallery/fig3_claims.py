#!/usr/bin/python3
"""Adds the gallery's claims list to gallery/fig3/summary.json (written by make_gallery.sh).

  /usr/bin/python3 gallery/fig3_claims.py gallery/fig3/summary.json

Each entry: the paper's statement that Fig. 3/4 tests, what the paper says, what the runs show
(pooled over their realisations, window strain 1000-1500), and whether they agree. The verdict
is the paper's criterion, g(0.01 L) >= 3 on the pooled g(r).
"""
import json
import sys

THRESHOLD = 3.0
CHANGED = {"b": "straight fibers (theta_eq = phi_eq = 0)", "c": "no friction (mu_stat = 0)",
           "d": "flexible fibers (S_eff = 0.0005)"}


def g_text(e):
    text = f"g(0.01L) = {e['g_001L']:.2f} +- {e['g_001L_error']:.2f} pooled over {len(e['seeds'])} seeds"
    if "g_002_02L" in e:  # the measures beside the criterion (flocsim analyze)
        text += (f"; beside it g(0.02-0.2L) = {e['g_002_02L']:.2f} +- {e['g_002_02L_error']:.2f}, "
                 f"S(k_min) = {e['S_k_min']:.2f} (ideal gas 1 for both)")
    return text


def main():
    path = sys.argv[1]
    s = json.load(open(path))
    a = s["fig3a"]
    floc_sizes = {seed: r["flocs"] for seed, r in a["runs"].items()}
    spans = all(r["largest_floc_spans_share"] > 0.5 for r in a["runs"].values())
    claims = [
        {"claim": "stiff, curved fibers with strong static friction flocculate (Fig. 3(a))",
         "paper": "flocculated: g(0.01L) >= 3",
         "flocsim": g_text(a) + ("; the verdict holds on the pooled estimate, but its standard "
                                 "error exceeds its distance from 3: not yet decided"
                                 if a["g_001L"] - a["g_001L_error"] < THRESHOLD else ""),
         "agrees": bool(a["flocculated"])},
    ]
    for c, what in CHANGED.items():
        e = s[f"fig3{c}"]
        claims.append({"claim": f"removing one ingredient, {what}, leaves the suspension "
                                f"homogeneous (Fig. 3({c}))",
                       "paper": "homogeneous: g(0.01L) < 3",
                       "flocsim": g_text(e), "agrees": not e["flocculated"]})
    claims.append({"claim": "Fig. 3(a) at steady state has <n_c> ~ 3",
                   "paper": "<n_c> ~ 3 (Fig. 4(b))",
                   "flocsim": f"<n_c> = {a['n_c']:.2f} (segment-pair contacts per fiber)" + (
                       f"; {a['n_c_fiber_pairs']:.2f} distinct other fibers per fiber"
                       if "n_c_fiber_pairs" in a else ""),
                   "agrees": abs(a["n_c"] - 3.0) < 1.0})
    claims.append({"claim": "Fig. 3(a) holds two flocs",
                   "paper": "two fiber flocs in the box",
                   "flocsim": "floc sizes at the last frame: " + "; ".join(
                       f"{seed}: {sizes}" for seed, sizes in floc_sizes.items()) +
                       ("; the floc is joined to its own image across the box (2 L box)"
                        if spans else ""),
                   "agrees": all(len(sizes) == 2 for sizes in floc_sizes.values())})
    s["claims"] = claims
    with open(path, "w") as f:
        json.dump(s, f, indent=2)
    for c in claims:
        print(f"{'agrees' if c['agrees'] else 'DISAGREES'}: {c['claim']}: {c['flocsim']}")


if __name__ == "__main__":
    main()
