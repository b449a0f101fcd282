#!/usr/bin/python3
"""A bimodal length mix against the monodisperse Fig. 3(a) (scenes/fig3a_bimodal.toml).

  /usr/bin/python3 gallery/realistic/plot_bimodal.py --bimodal B1.h5 [B2.h5 ...] \
      --reference R1.h5 [R2.h5 ...] [--from STRAIN] [--out DIR]

Each FILE.h5 comes with FILE.json, its `flocsim analyze --json --from STRAIN`. From the
trajectories' tracked floc ids (/particles/fibers/floc_id) and each fiber's class
(/parameters/fiber_class, fiber_segments) it follows, frame by frame, the largest floc's share of
the fibers and, in the mix, the share of the largest floc's fibers that are long; from the JSON
the window means per class (contacts per fiber, shares in flocs and in the largest floc). Writes
OUT/bimodal.png and OUT/summary.json (per run and over the seeds, the claims).
"""
import argparse
import json
import math
import os
import subprocess
import sys

import h5py
import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sweep_runs import write_summary  # noqa: E402


def frame_series(path):
    """Per frame: strain, the largest floc's share of the fibers, and of its fibers the share in
    each class (None for a monodisperse run)."""
    with h5py.File(path, "r") as f:
        ids = f["/particles/fibers/floc_id/value"][()]
        strain = f["/particles/fibers/floc_id/time"][()]
        parameters = f["/parameters"]
        classes = parameters["fiber_class"][()] if "fiber_class" in parameters else None
        segments = parameters["fiber_segments"][()] if "fiber_segments" in parameters else None
    fibers = ids.shape[1]
    largest, long_share = [], []
    for row in ids:
        members = row[row >= 0]
        if members.size == 0:
            largest.append(0.0)
            long_share.append(float("nan"))
            continue
        values, counts = np.unique(members, return_counts=True)
        biggest = values[np.argmax(counts)]
        in_largest = row == biggest
        largest.append(float(in_largest.sum()) / fibers)
        if segments is not None:
            longest = segments.max()
            long_share.append(float((in_largest & (segments == longest)).sum()) / in_largest.sum())
    return {"strain": strain.tolist(), "largest_share": largest,
            "long_share_of_largest": long_share if segments is not None else None,
            "classes": None if classes is None else int(classes.max()) + 1}


def mean_error(values):
    """Mean over the seeds and its standard error from their spread (None for one seed)."""
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return None, None
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, None
    s2 = sum((x - m) ** 2 for x in v) / (len(v) - 1)
    return m, math.sqrt(s2 / len(v))


def text(m, e, spec=".3f"):
    return f"{m:{spec}}" if e is None else f"{m:{spec}} ± {e:{spec}}"


def percent(value):
    """text() of a pooled share {"mean", "error"} in percent."""
    e = value["error"]
    return text(100 * value["mean"], None if e is None else 100 * e, ".0f")


def run_entry(path):
    with open(os.path.splitext(path)[0] + ".json") as handle:
        a = json.load(handle)
    with h5py.File(path, "r") as f:
        seed = int(f["/parameters"].attrs["seed"])
    entry = {"file": path, "seed": seed, "window": [a["from_strain"], a["to_strain"]],
             "g_001L": a["g_001L"], "n_c": a["n_c_segment_pairs"]["mean"],
             "g_band": a["g_band"]["mean"],
             "largest_floc_share_last": a["largest_floc_share"], "classes": []}
    for c in a["classes"]:
        entry["classes"].append({
            "segments": c["segments"], "fibers": c["fibers"], "S_eff": c["stiffness"],
            "n_c": c["n_c"]["mean"], "n_c_fibers": c["n_c_fibers"]["mean"],
            "in_flocs": c["in_flocs"]["mean"], "in_largest": c["in_largest"]["mean"],
            "share_of_largest": c["share_of_largest"]["mean"],
            "g_001L_within_class": c["g_001L"]})
    series = frame_series(path)
    window = [k for k, s in enumerate(series["strain"]) if s >= a["from_strain"]]
    entry["largest_share_window"] = float(np.mean([series["largest_share"][k] for k in window]))
    return entry, series


def version():
    try:
        return subprocess.run(["./build/flocsim", "--version"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bimodal", nargs="+", required=True)
    parser.add_argument("--reference", nargs="+", required=True)
    parser.add_argument("--from", dest="from_strain", type=float, default=100.0)
    parser.add_argument("--out", default="gallery/realistic/bimodal")
    a = parser.parse_args()

    mixed = [run_entry(p) for p in a.bimodal]
    mono = [run_entry(p) for p in a.reference]
    for entry, _ in mixed:
        if len(entry["classes"]) != 2:
            sys.exit(f"plot_bimodal: {entry['file']} is not a run of two classes")

    def over_seeds(entries, key):
        return mean_error([e[key] for e, _ in entries])

    def class_over_seeds(k, key):
        return mean_error([e["classes"][k][key] for e, _ in mixed])

    pooled = {"bimodal": {}, "fig3a": {}, "classes": []}
    for name, entries in (("bimodal", mixed), ("fig3a", mono)):
        for key in ("g_001L", "n_c", "g_band", "largest_share_window"):
            m, e = over_seeds(entries, key)
            pooled[name][key] = {"mean": m, "error": e}
    for k in range(2):
        c = {"segments": mixed[0][0]["classes"][k]["segments"],
             "S_eff": mixed[0][0]["classes"][k]["S_eff"]}
        for key in ("n_c", "n_c_fibers", "in_flocs", "in_largest", "share_of_largest"):
            m, e = class_over_seeds(k, key)
            c[key] = {"mean": m, "error": e}
        pooled["classes"].append(c)

    os.makedirs(a.out, exist_ok=True)
    fig, (ax_size, ax_share, ax_nc) = plt.subplots(1, 3, figsize=(14.0, 4.2))
    for entries, colour, label in ((mono, "tab:gray", "fig3a (N_seg 5)"),
                                   (mixed, "tab:blue", "bimodal (N_seg 3 and 7)")):
        for i, (entry, series) in enumerate(entries):
            ax_size.plot(series["strain"], series["largest_share"], color=colour, alpha=0.8,
                         lw=1.0, label=label if i == 0 else None)
    for i, (entry, series) in enumerate(mixed):
        ax_share.plot(series["strain"], series["long_share_of_largest"], color="tab:blue",
                      lw=1.0, alpha=0.8, label="7-segment fibers in the largest floc" if i == 0
                      else None)
    ax_share.axhline(0.5, color="k", ls=":", lw=1.0, label="their share of all fibers")
    for ax in (ax_size, ax_share):
        ax.axvline(a.from_strain, color="k", lw=0.6, alpha=0.4)
        ax.set_xlabel("strain")
    ax_size.set_ylabel("largest floc / N_fib")
    ax_size.legend(fontsize=8)
    ax_share.set_ylabel("share of the largest floc's fibers")
    ax_share.set_ylim(0, 1)
    ax_share.legend(fontsize=8, loc="lower right")
    labels, values, errors = [], [], []
    for name, key in (("fig3a", "n_c"), ("bimodal", "n_c")):
        labels.append(f"{name}\nall")
        values.append(pooled[name][key]["mean"])
        errors.append(pooled[name][key]["error"] or 0.0)
    for c in pooled["classes"]:
        labels.append(f"bimodal\nN_seg {c['segments']}")
        values.append(c["n_c"]["mean"])
        errors.append(c["n_c"]["error"] or 0.0)
    ax_nc.bar(range(len(values)), values, yerr=errors, capsize=4,
              color=["tab:gray", "tab:blue", "tab:cyan", "tab:purple"])
    ax_nc.set_xticks(range(len(values)), labels, fontsize=8)
    ax_nc.set_ylabel(f"<n_c> (segment pairs per fiber), strain {a.from_strain:g}–"
                     f"{mixed[0][0]['window'][1]:g}")
    fig.suptitle("Bimodal lengths at the Fig. 3(a) conditions: mean ± standard error over "
                 f"{len(mixed)} seeds each")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "bimodal.png"), dpi=110)

    short, long_ = pooled["classes"]
    long_share = long_["share_of_largest"]
    z_share = ((long_share["mean"] - 0.5) / long_share["error"]
               if long_share["error"] else float("inf"))

    def z(key):
        """Difference long - short over the seeds, in units of its combined error."""
        d = long_[key]["mean"] - short[key]["mean"]
        e = math.hypot(long_[key]["error"] or 0.0, short[key]["error"] or 0.0)
        return d / e if e > 0 else (float("inf") if d > 0 else float("-inf"))

    # Share of the contact ends on long fibers (equal counts per class): n_c,long / sum n_c.
    contact_share = mean_error([e["classes"][1]["n_c"] / (e["classes"][0]["n_c"] + e["classes"][1]["n_c"])
                                for e, _ in mixed])
    carries = z("n_c") > 2.0 and z("in_flocs") > 2.0
    fewer_short = z("in_flocs") > 2.0
    claims = [
        {"claim": "Flocculation depends on fiber length (the introduction, after Soszynski and "
                  "Kerekes 1988 and Kerekes and Schell 1995): longer fibers flocculate more.",
         "paper": "cited from experiments, not simulated: the paper's fibers all have one length",
         "flocsim": f"in a half-and-half mix of 3- and 7-segment fibers (the same material), over "
                    f"strain {a.from_strain:g}–{mixed[0][0]['window'][1]:g} and {len(mixed)} seeds: "
                    f"{percent(long_['in_flocs'])}% of the long fibers are in a floc against "
                    f"{percent(short['in_flocs'])}% of the short ones, and each touches "
                    f"{text(long_['n_c']['mean'], long_['n_c']['error'], '.1f')} segments against "
                    f"{text(short['n_c']['mean'], short['n_c']['error'], '.1f')}: the long fibers "
                    f"hold {percent({'mean': contact_share[0], 'error': contact_share[1]})}% of the "
                    f"contacts; the largest floc is {percent(long_share)}% long fibers, near their "
                    f"50% share of all fibers",
         "agrees": bool(carries)},
        {"claim": "Three-segment fibers flocculate less readily than five-segment ones at the same "
                  "curvature (Fig. 7(b): their onset is shifted to larger curvatures).",
         "paper": "separate suspensions of 3- and 5-segment fibers, r_p 75",
         "flocsim": f"tested in the mix only, where both lengths have the curvature of theta_eq "
                    f"0.8: {percent(short['in_flocs'])}% "
                    f"of the 3-segment fibers are in a floc against "
                    f"{percent(long_['in_flocs'])}% "
                    f"of the 7-segment ones; the short fibers are also "
                    f"{short['S_eff'] / long_['S_eff']:.0f} times stiffer (S_eff "
                    f"{short['S_eff']:.2g} against {long_['S_eff']:.2g}: the same E_Y I), so "
                    f"length and stiffness act together",
         "agrees": bool(fewer_short)},
    ]
    summary = {
        "scene": "scenes/fig3a_bimodal.toml",
        "reference_scene": "scenes/fig3a.toml",
        "window": [a.from_strain, mixed[0][0]["window"][1]],
        "flocsim_version": version(),
        "bimodal_runs": [e for e, _ in mixed],
        "reference_runs": [e for e, _ in mono],
        "pooled": pooled,
        "long_share_of_largest_z": z_share,
        "long_share_of_contacts": {"mean": contact_share[0], "error": contact_share[1]},
        "z_long_minus_short": {"n_c": z("n_c"), "in_flocs": z("in_flocs")},
        "claims": claims,
    }
    write_summary(a.out, summary, [c["flocsim"] for c in claims])


if __name__ == "__main__":
    main()
