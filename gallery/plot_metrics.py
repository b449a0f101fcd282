#!/usr/bin/python3
"""Plots like the paper's Fig. 4 from flocsim trajectories (H5MD files).

  /usr/bin/python3 gallery/plot_metrics.py RUN [RUN ...] [--labels a,b,...] [--out DIR]

writes DIR/g_r.png (g(r) against r/L, Fig. 4a) and DIR/n_c.png (<n_c> against strain, Fig. 4b),
one curve per RUN with a legend. A RUN is a trajectory (.h5), whose g(r) is read from
/analysis/g_r (written by `flocsim run` and `flocsim analyze`), or the JSON that
`flocsim analyze A.h5 B.h5 --json` prints for realisations of one scene: its pooled g(r), and
the <n_c> curves of each of its trajectories (the first solid, the others dashed).
<n_c> is read from /observables/contacts_per_fiber.
Needs Debian's python3-matplotlib and python3-h5py (scripts/install-deps.sh installs them).
"""
import argparse
import json
import os
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_n_c(path):
    with h5py.File(path, "r") as f:
        n_c = f["observables/contacts_per_fiber"]
        return n_c["time"][()], n_c["value"][()]


def read_pooled(path):
    with open(path) as f:
        a = json.load(f)
    if "runs" not in a or "g_r" not in a:
        sys.exit(f"{path}: not the JSON of `flocsim analyze A.h5 B.h5 --json`")
    g_r = np.array(a["g_r"], dtype=float)
    return {
        "r": g_r[:, 0], "g": g_r[:, 1], "g_err": g_r[:, 2], "g_001L": float(a["g_001L"]),
        "n_c_curves": [read_n_c(p) for p in a["files"]],
        "name": os.path.splitext(os.path.basename(path))[0],
        "note": f" ({len(a['files'])} runs pooled)",
    }


def read_run(path):
    if path.endswith(".json"):
        return read_pooled(path)
    with h5py.File(path, "r") as f:
        if "analysis" not in f or "g_r" not in f["analysis"]:
            sys.exit(f"{path}: no /analysis/g_r; run `flocsim analyze {path}` first")
        g_r = f["analysis/g_r"][()]
        n_c = f["observables/contacts_per_fiber"]
        name = f["parameters"].attrs.get("scene", b"")
        g001 = f["analysis"].attrs["g_001L"]
        return {
            "r": g_r[:, 0], "g": g_r[:, 1], "g_err": g_r[:, 2],
            "n_c_curves": [(n_c["time"][()], n_c["value"][()])], "g_001L": float(g001),
            "name": os.path.splitext(os.path.basename(path))[0], "scene": name, "note": "",
        }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="trajectory files (.h5)")
    ap.add_argument("--labels", help="comma-separated legend labels (default: file stems)")
    ap.add_argument("--out", default=".", help="output folder")
    a = ap.parse_args()
    runs = [read_run(p) for p in a.runs]
    labels = a.labels.split(",") if a.labels else [r["name"] for r in runs]
    if len(labels) != len(runs):
        sys.exit(f"--labels has {len(labels)} entries for {len(runs)} runs")
    os.makedirs(a.out, exist_ok=True)

    fig, ax = plt.subplots(figsize=(5, 4))
    for r, label in zip(runs, labels):
        ax.errorbar(r["r"], r["g"], yerr=r["g_err"], marker="o", ms=3, lw=1, capsize=0,
                    label=f"{label}  g(0.01L) = {r['g_001L']:.2f}{r['note']}")
    ax.axhline(3.0, color="grey", ls=":", lw=1)
    ax.set_xlabel("r / L")
    ax.set_ylabel("g(r)")
    ax.set_title("Pair distribution of fiber centres (cf. Fig. 4a)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "g_r.png"), dpi=150)

    fig, ax = plt.subplots(figsize=(5, 4))
    for r, label in zip(runs, labels):
        color = None
        for k, (strain, n_c) in enumerate(r["n_c_curves"]):
            line, = ax.plot(strain, n_c, lw=1, color=color, ls="-" if k == 0 else "--",
                            label=label if k == 0 else None)
            color = line.get_color()
    ax.set_xlabel("strain")
    ax.set_ylabel("<n_c>")
    ax.set_title("Contacts per fiber (cf. Fig. 4b)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "n_c.png"), dpi=150)
    print(f"wrote {a.out}/g_r.png and {a.out}/n_c.png")


if __name__ == "__main__":
    main()
