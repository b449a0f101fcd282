#!/usr/bin/python3
"""Plots of a flocsim sweep table (sweep.csv), from the table alone.

  map    two varied keys as x and y, one marker per point: filled = flocculated (pooled
         g(0.01L) >= threshold), open = homogeneous (the paper's Figs. 6, 7)
  curve  one metric column against one varied key, with its standard error as error bars where
         the table has one (g_001L_error); one curve per value of the other varied keys (the
         paper's Figs. 5, 8, 9, 11)

Usage: sweep_report.py DIR/sweep.csv [--map X,Y] [--curve X,METRIC] [--report DIR/sweep.json]
Writes DIR/map.png and DIR/curve.png beside the table and prints their paths. Without --map or
--curve, the [report] section of the sweep file (recorded in sweep.json) decides, else the first
two varied keys and g_001L against the first. Exit status 2 for a column the table lacks.
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Columns that are not varied keys (sweep_command.cpp writes them after the varied keys).
NOT_KEYS = {"point", "g_001L", "g_001L_error", "flocculated", "n_c", "eta_sp", "pp_xz", "flocs",
            "seeds", "wall_s", "g_002_02L", "g_002_02L_error", "n_c_fiber_pairs", "S_k_min",
            "failed_runs", "seed_values", "flocsim_version", "runs", "scene"}
ERRORS = {"g_001L": "g_001L_error"}
LABELS = {"g_001L": "g(0.01 L)", "n_c": "<n_c>", "eta_sp": "eta_sp", "pp_xz": "<pp>_xz",
          "flocs": "flocs (last frame)", "wall_s": "wall time [s]", "g_002_02L": "g(r), 0.02-0.2 L"}


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def fail(message):
    print(f"sweep_report: {message}", file=sys.stderr)
    sys.exit(2)


def pair(text, what):
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or not all(parts):
        fail(f"--{what} {text}: allowed: two comma-separated names, X,Y")
    return parts


def draw_map(rows, keys, x, y, out):
    fig, ax = plt.subplots(figsize=(5, 4))
    for verdict, label in (("1", "flocculated"), ("0", "homogeneous")):
        pts = [(number(r[x]), number(r[y])) for r in rows if r["flocculated"] == verdict]
        if pts:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=70, label=label,
                       facecolors="tab:blue" if verdict == "1" else "none", edgecolors="tab:blue")
    # A point whose runs the engine all stopped has no verdict (an empty cell).
    stopped = [(number(r[x]), number(r[y])) for r in rows if r["flocculated"] == ""]
    if stopped:
        ax.scatter([p[0] for p in stopped], [p[1] for p in stopped], s=70, marker="x",
                   color="tab:red", label="every run stopped by the engine")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title("floc verdict (filled: g(0.01L) >= threshold)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def draw_curve(rows, keys, x, metric, out):
    others = [k for k in keys if k != x]
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in others), []).append(r)
    fig, ax = plt.subplots(figsize=(5, 4))
    for label, members in sorted(groups.items()):
        members.sort(key=lambda r: number(r[x]))
        xs = [number(r[x]) for r in members]
        ys = [number(r[metric]) if r[metric] != "" else float("nan") for r in members]
        err = ERRORS.get(metric)
        es = [number(r[err]) or 0.0 for r in members] if err else None
        name = ", ".join(f"{k} = {v}" for k, v in zip(others, label)) or None
        ax.errorbar(xs, ys, yerr=es, marker="o", capsize=3, label=name)
    ax.set_xlabel(x)
    ax.set_ylabel(LABELS.get(metric, metric))
    if others:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("table")
    p.add_argument("--map")
    p.add_argument("--curve")
    p.add_argument("--report", help="sweep.json, for the sweep file's [report] choices")
    a = p.parse_args()
    with open(a.table, newline="") as f:
        reader = csv.DictReader(f)
        columns = reader.fieldnames or []
        rows = list(reader)
    if not rows:
        fail(f"{a.table}: no rows")
    keys = [c for c in columns if c not in NOT_KEYS]
    report = {}
    if a.report and os.path.exists(a.report):
        with open(a.report) as f:
            report = json.load(f).get("report", {})
    out_dir = os.path.dirname(os.path.abspath(a.table))

    if a.map:
        map_xy = pair(a.map, "map")
    else:
        map_xy = report.get("map") or (keys[:2] if len(keys) >= 2 else None)
    if a.curve:
        curve = pair(a.curve, "curve")
    else:
        curve = report.get("curve") or ([keys[0], "g_001L"] if keys else None)
    for names, what in ((map_xy, "map"), (curve, "curve")):
        for name in names or []:
            if name not in columns:
                fail(f"--{what}: {name} is not a column of {a.table}; allowed: "
                     f"{', '.join(c for c in columns if c not in ('runs', 'scene'))}")
    if map_xy:
        out = os.path.join(out_dir, "map.png")
        draw_map(rows, keys, map_xy[0], map_xy[1], out)
        print(out)
    if curve:
        out = os.path.join(out_dir, "curve.png")
        draw_curve(rows, keys, curve[0], curve[1], out)
        print(out)


if __name__ == "__main__":
    main()
