#!/usr/bin/python3
"""Plots like the paper's Fig. 4 from flocsim trajectories (H5MD files).

  /usr/bin/python3 gallery/plot_metrics.py RUN.h5 [RUN.h5 ...] [--labels a,b,...] [--out DIR]

writes DIR/g_r.png (g(r) against r/L, Fig. 4a) and DIR/n_c.png (<n_c> against strain, Fig. 4b),
one curve per run with a legend. g(r) is read from /analysis/g_r, written by `flocsim run` and
`flocsim analyze`; <n_c> from /observables/contacts_per_fiber.
Needs Debian's python3-matplotlib and python3-h5py (scripts/install-deps.sh installs them).
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_run(path):
    with h5py.File(path, "r") as f:
        if "analysis" not in f or "g_r" not in f["analysis"]:
            sys.exit(f"{path}: no /analysis/g_r; run `flocsim analyze {path}` first")
        g_r = f["analysis/g_r"][()]
        n_c = f["observables/contacts_per_fiber"]
        name = f["parameters"].attrs.get("scene", b"")
        g001 = f["analysis"].attrs["g_001L"]
        return {
            "r": g_r[:, 0], "g": g_r[:, 1], "g_err": g_r[:, 2],
            "strain": n_c["time"][()], "n_c": n_c["value"][()], "g_001L": float(g001),
            "name": os.path.splitext(os.path.basename(path))[0], "scene": name,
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
                    label=f"{label}  g(0.01L) = {r['g_001L']:.2f}")
    ax.axhline(3.0, color="grey", ls=":", lw=1)
    ax.set_xlabel("r / L")
    ax.set_ylabel("g(r)")
    ax.set_title("Pair distribution of fiber centres (cf. Fig. 4a)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "g_r.png"), dpi=150)

    fig, ax = plt.subplots(figsize=(5, 4))
    for r, label in zip(runs, labels):
        ax.plot(r["strain"], r["n_c"], lw=1, label=label)
    ax.set_xlabel("strain")
    ax.set_ylabel("<n_c>")
    ax.set_title("Contacts per fiber (cf. Fig. 4b)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "n_c.png"), dpi=150)
    print(f"wrote {a.out}/g_r.png and {a.out}/n_c.png")


if __name__ == "__main__":
    main()
