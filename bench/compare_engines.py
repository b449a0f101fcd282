#!/usr/bin/python3
"""Compares the statistics of two sets of runs (two engines, two steps, ...) of one scene.

Trajectories of a suspension are chaotic beyond a strain of about 1, so two engines are compared
on statistics, not trajectories: per run and strain window the mean of each quantity, then over
the runs (independent seeds) the mean with its standard error from the spread between them.
A difference is "within the spread" when it is at most twice the combined standard error; the
<n_c> of the two sets must also agree within 3 %.

  /usr/bin/python3 bench/compare_engines.py --a old/fig3a_s*.h5 --b new/fig3a_s*.h5 \\
      --window 20:200 --window 1000:1500

A run's window statistics can be kept as a small JSON record instead of its trajectory, so that a
comparison can gather seeds run at different times and on different machines:

  /usr/bin/python3 bench/compare_engines.py --summarize old/fig3a_s1.h5 --engine 5b44ef8 \\
      --window 20:200 --window 1000:1500 --out records/old     # writes records/old/fig3a_s1.json
  /usr/bin/python3 bench/compare_engines.py --a records/old/*.json --b new/fig3a_s*.h5 --window 1000:1500

--a and --b take trajectories (.h5) and records (.json) alike; a record answers only for the
windows it was made with, and one seed may appear once per set.

Quantities per window: <n_c> (segment contacts per fiber; its per-run error from blocking, which
corrects for the autocorrelation of the frames), stuck and sliding fractions of the contacts,
eta_sp (sigma_p,xz), <pp>_xz, g(r) averaged over 0.02-0.2 L (fiber centres, Lees-Edwards minimum
image), the largest floc as a fraction of the fibers, and the number of flocs of >= 2 fibers.
"""
import argparse
import json
import math
import os
import sys

import h5py
import numpy as np


def blocking_error(x):
    """Standard error of the mean of a correlated series (Flyvbjerg & Petersen 1989): the
    largest naive error over the levels of pairwise block averaging that keep >= 4 blocks."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return float("nan")
    best = np.std(x, ddof=1) / math.sqrt(len(x))
    while len(x) >= 8:
        x = 0.5 * (x[: len(x) // 2 * 2 : 2] + x[1 : len(x) // 2 * 2 : 2])
        best = max(best, np.std(x, ddof=1) / math.sqrt(len(x)))
    return float(best)


def observable(f, name):
    group = f["observables"][name]
    return np.asarray(group["time"]), np.asarray(group["value"])


def floc_ids(f):
    for path in ("particles/fibers/floc_id", "observables/floc_id"):
        if path in f:
            return np.asarray(f[path]["time"]), np.asarray(f[path]["value"])
    return None, None


def g_r_band(f, frames, lo=0.02, hi=0.2, width=0.02):
    """g(r) of the fiber centres pooled over `frames`, averaged over the bins in [lo, hi) L."""
    par = f["parameters"].attrs
    side, length = float(par["box_side"]), float(par["fiber_length"])
    fiber = np.asarray(f["particles/segments/fiber_index"])
    n_fib = int(fiber.max()) + 1
    pos = f["particles/segments/position/value"]
    offsets = np.asarray(f["observables/lees_edwards_offset/value"])
    edges = np.arange(lo, hi + 1e-9, width) * length
    counts = np.zeros(len(edges) - 1)
    iu = np.triu_indices(n_fib, 1)
    for k in frames:
        r = np.asarray(pos[k])
        centres = np.zeros((n_fib, 3))
        np.add.at(centres, fiber, r)
        centres /= np.bincount(fiber)[:, None]
        d = centres[None, :, :] - centres[:, None, :]
        nz = np.round(d[..., 2] / side)
        d[..., 0] -= nz * offsets[k]
        d[..., 2] -= nz * side
        d[..., 0] -= np.round(d[..., 0] / side) * side
        d[..., 1] -= np.round(d[..., 1] / side) * side
        dist = np.linalg.norm(d, axis=-1)[iu]
        counts += np.histogram(dist, bins=edges)[0]
    shells = 4.0 / 3.0 * math.pi * (edges[1:] ** 3 - edges[:-1] ** 3)
    ideal = len(frames) * 0.5 * n_fib * (n_fib - 1) * shells / side**3
    return float(np.mean(counts / ideal))


def run_statistics(path, window):
    s0, s1 = window
    with h5py.File(path, "r") as f:
        t, n_c = observable(f, "contacts_per_fiber")
        if len(t) >= 2 and t[-1] < s1 - (t[-1] - t[-2]) - 1e-9:
            return None  # the run stopped before the window's end (an instability, exit 3)
        sel = np.nonzero((t >= s0 - 1e-9) & (t <= s1 + 1e-9))[0]
        if len(sel) < 2:
            raise SystemExit(f"{path}: fewer than 2 frames in strain {s0}-{s1} (run reaches {t[-1]:.4g})")
        out = {"n_c": float(np.mean(n_c[sel])), "n_c_error": blocking_error(n_c[sel])}
        _, stuck = observable(f, "stuck_contacts")
        _, sliding = observable(f, "sliding_contacts")
        total = np.maximum(stuck[sel] + sliding[sel], 1)
        out["stuck_fraction"] = float(np.mean(stuck[sel] / total))
        out["sliding_fraction"] = float(np.mean(sliding[sel] / total))
        _, stress = observable(f, "stress")
        out["eta_sp"] = float(np.mean(stress[sel, 0, 2]))
        _, pp = observable(f, "orientation_tensor")
        out["pp_xz"] = float(np.mean(pp[sel, 0, 2]))
        out["g_002_02L"] = g_r_band(f, sel)
        _, ids = floc_ids(f)
        if ids is not None:
            largest, flocs = [], []
            for k in sel:
                sizes = np.bincount(ids[k][ids[k] >= 0])
                largest.append(sizes.max() / len(ids[k]) if len(sizes) else 0.0)
                flocs.append(int(np.sum(sizes >= 2)))
            out["largest_floc_fraction"] = float(np.mean(largest))
            out["flocs"] = float(np.mean(flocs))
        return out


def window_key(window):
    return f"{window[0]:g}:{window[1]:g}"


def run_record(path, windows, engine):
    """The window statistics of one trajectory with what identifies the run."""
    with h5py.File(path, "r") as f:
        par = f["parameters"].attrs
        t, _ = observable(f, "contacts_per_fiber")
        creator = f["h5md/creator"].attrs.get("version", "")
        creator = creator.decode() if isinstance(creator, bytes) else str(creator)
        record = {"trajectory": os.path.basename(path), "engine": engine or creator,
                  "creator_version": creator,
                  "scene_text": str(par["scene"]), "seed": int(par["seed"]), "dt": float(par["dt"]),
                  "fibers": int(par["fibers"]), "strain_reached": float(t[-1]) if len(t) else 0.0}
    record["windows"] = {window_key(w): run_statistics(path, w) for w in windows}
    return record


class Run:
    """One run of a set: a trajectory, or the record of one (--summarize)."""

    def __init__(self, path):
        self.path = path
        if path.endswith(".json"):
            with open(path) as f:
                self.record = json.load(f)
            self.seed = self.record["seed"]
        else:
            self.record = None
            with h5py.File(path, "r") as f:
                self.seed = int(f["parameters"].attrs["seed"])

    def statistics(self, window):
        if self.record is None:
            return run_statistics(self.path, window)
        key = window_key(window)
        if key not in self.record["windows"]:
            raise SystemExit(f"{self.path}: no statistics for strain {key} (the record holds "
                             f"{', '.join(self.record['windows']) or 'none'}); summarize the trajectory again")
        return self.record["windows"][key]


def load_set(paths, label):
    runs = [Run(p) for p in paths]
    seen = {}
    for r in runs:
        if r.seed in seen:
            raise SystemExit(f"set {label}: seed {r.seed} appears twice ({seen[r.seed]} and {r.path}); "
                             "each seed is one independent run")
        seen[r.seed] = r.path
    return runs


def parse_window(text):
    try:
        window = tuple(float(v) for v in text.split(":"))
        if len(window) != 2 or not window[0] < window[1]:
            raise ValueError
    except ValueError:
        raise SystemExit(f"--window {text!r}: expected FROM:TO with FROM < TO")
    return window


QUANTITIES = ["n_c", "stuck_fraction", "sliding_fraction", "eta_sp", "pp_xz", "g_002_02L",
              "largest_floc_fraction", "flocs"]


def pooled(runs, q):
    values = np.array([r[q] for r in runs if q in r])
    if len(values) == 0:
        return float("nan"), float("nan")
    mean = float(np.mean(values))
    error = float(np.std(values, ddof=1) / math.sqrt(len(values))) if len(values) > 1 else float("nan")
    return mean, error


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--a", nargs="+", help="runs of set A (one per seed): trajectories or records")
    ap.add_argument("--b", nargs="+", help="runs of set B (one per seed): trajectories or records")
    ap.add_argument("--window", action="append", required=True,
                    help="strain window FROM:TO (repeatable)")
    ap.add_argument("--label-a", default="A")
    ap.add_argument("--label-b", default="B")
    ap.add_argument("--summarize", nargs="+", metavar="RUN.h5",
                    help="write each trajectory's window statistics to OUT/STEM.json instead of comparing")
    ap.add_argument("--out", help="with --summarize: the folder of the records")
    ap.add_argument("--engine", default="",
                    help="with --summarize: the engine build (default: the trajectory's /h5md/creator version)")
    args = ap.parse_args()
    windows = [parse_window(text) for text in args.window]
    if args.summarize:
        if not args.out:
            raise SystemExit("--summarize needs --out DIR")
        os.makedirs(args.out, exist_ok=True)
        for path in args.summarize:
            record = run_record(path, windows, args.engine)
            short = [k for k, v in record["windows"].items() if v is None]
            if short:
                print(f"{path}: ends at strain {record['strain_reached']:g}, before the end of {', '.join(short)}")
            target = os.path.join(args.out, os.path.splitext(os.path.basename(path))[0] + ".json")
            with open(target, "w") as f:
                json.dump(record, f, indent=1, sort_keys=True)
                f.write("\n")
            print(f"{path} -> {target}")
        return 0
    if not args.a or not args.b:
        raise SystemExit("give --a and --b (or --summarize)")
    set_a, set_b = load_set(args.a, args.label_a), load_set(args.b, args.label_b)
    all_agree = True
    for window in windows:
        a, b = [], []
        for runs, members in ((a, set_a), (b, set_b)):
            for r in members:
                stats = r.statistics(window)
                if stats is None:
                    print(f"{r.path}: ends before strain {window[1]:g}, left out of this window")
                else:
                    runs.append(stats)
        if len(a) < 2 or len(b) < 2:
            print(f"strain {window[0]:g}-{window[1]:g}: fewer than 2 complete runs in a set")
            all_agree = False
            continue
        print(f"\nstrain {window[0]:g}-{window[1]:g}: {len(a)} runs of {args.label_a}, "
              f"{len(b)} of {args.label_b}")
        print(f"| quantity | {args.label_a} | {args.label_b} | difference / combined SE | agrees |")
        print("|---|---|---|---|---|")
        for q in QUANTITIES:
            ma, ea = pooled(a, q)
            mb, eb = pooled(b, q)
            if math.isnan(ma) or math.isnan(mb):
                continue
            combined = math.hypot(ea, eb)
            z = (mb - ma) / combined if combined > 0 else (0.0 if mb == ma else math.inf)
            agrees = abs(z) <= 2.0
            if q == "n_c":
                agrees = agrees and abs(mb - ma) <= 0.03 * abs(ma)
            all_agree = all_agree and agrees
            print(f"| {q} | {ma:.4g} ± {ea:.2g} | {mb:.4g} ± {eb:.2g} | {z:+.2f} | "
                  f"{'yes' if agrees else 'NO'} |")
        within = [r["n_c_error"] for r in a + b]
        print(f"(per-run blocking error of <n_c>: {min(within):.2g} to {max(within):.2g})")
    print("\nall within the spread" if all_agree else "\nsome differences exceed the spread")
    return 0 if all_agree else 1


if __name__ == "__main__":
    sys.exit(main())
