#!/usr/bin/python3
"""The first bins of g(r) per strain window, counted from the trajectory itself.

  /usr/bin/python3 gallery/first_bins.py RUN.h5 [--windows 100:200,500:760,...]

For each window: the frames in it, g in the first three bins (width 0.02 L), how many frames hold
a pair of fiber centres within 0.02 L, the median over frames of the closest centre pair, and
the share of the centre pairs within 0.1 L in the window's first frame that are within it in its
last (the "close pairs" line of `flocsim analyze`).
It is an independent count (numpy, not the engine's code) of what `flocsim analyze --from S`
reports, and it shows what g(0.01L) rests on: in a small box an ideal gas puts ~0.05 pairs per
frame in the first bin, so a floc that freezes gives 0 or a fixed count there.
Fiber centres are means of their segment centres, unwrapped along the chain; separations use
the Lees–Edwards minimum image (shear along x, gradient along z, DESIGN §4.8).
Needs Debian's python3-h5py and python3-numpy.
"""
import argparse
import sys

import h5py
import numpy as np


def minimum_image(d, side, offset):
    d = d.copy()
    nz = np.round(d[..., 2] / side)
    d[..., 0] -= nz * offset
    d[..., 2] -= nz * side
    d[..., 0] -= np.round(d[..., 0] / side) * side
    d[..., 1] -= np.round(d[..., 1] / side) * side
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", help="flocsim trajectory (.h5)")
    ap.add_argument("--windows", default="0:100,100:200,200:470,500:760,760:1000,1000:1500",
                    help="comma-separated FROM:TO strain windows (inclusive)")
    a = ap.parse_args()
    windows = [tuple(map(float, w.split(":"))) for w in a.windows.split(",")]

    with h5py.File(a.run, "r") as f:
        side = float(f["particles/fibers/box/edges"][0])
        L = float(f["parameters"].attrs["fiber_length"])
        positions = f["particles/segments/position/value"]
        strain = f["particles/segments/position/time"][()]
        fiber = f["particles/segments/fiber_index"][()]
        le_strain = f["observables/lees_edwards_offset/time"][()]
        le_offset = f["observables/lees_edwards_offset/value"][()]
        N = int(fiber.max()) + 1
        width = 0.02 * L
        upper = np.triu_indices(N, 1)
        counts, closest, close = [], [], []
        for k in range(len(strain)):
            offset = float(np.interp(strain[k], le_strain, le_offset))
            p = positions[k]
            centres = np.empty((N, 3))
            for i in range(N):
                s = p[fiber == i]
                steps = minimum_image(np.diff(s, axis=0), side, offset)
                centres[i] = (s[0] + np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])).mean(axis=0)
            r = np.linalg.norm(minimum_image(centres[:, None] - centres[None], side, offset), axis=2)[upper]
            counts.append([np.count_nonzero((r >= j * width) & (r < (j + 1) * width)) for j in range(3)])
            closest.append(r.min() / L)
            close.append(r < 0.1 * L)
    counts, closest = np.array(counts), np.array(closest)
    pairs = N * (N - 1) / 2
    ideal = [pairs * 4 / 3 * np.pi * ((j + 1) ** 3 - j ** 3) * width ** 3 / side ** 3 for j in range(3)]
    print(f"{a.run}: {N} fibers, box {side / L:g} L; an ideal gas puts {ideal[0]:.4f} pairs per frame "
          f"in the first bin")
    print("window         frames  g(0.01L)  g(0.03L)  g(0.05L)  frames with a pair < 0.02 L  "
          "median closest pair  close pairs kept")
    for lo, hi in windows:
        m = (strain >= lo - 1e-9) & (strain <= hi + 1e-9)
        n = int(m.sum())
        if n == 0:
            print(f"{lo:6g}-{hi:<6g}  no frames")
            continue
        g = [counts[m, j].sum() / n / ideal[j] for j in range(3)]
        first, last = np.flatnonzero(m)[[0, -1]]
        start = close[first]
        kept = f"{np.count_nonzero(start & close[last]) / start.sum():.0%} of {start.sum()}" \
            if start.any() else "no close pairs"
        print(f"{lo:6g}-{hi:<6g}  {n:6d}  {g[0]:8.2f}  {g[1]:8.2f}  {g[2]:8.2f}  "
              f"{np.count_nonzero(counts[m, 0]):27d}  {np.median(closest[m]):.4f} L  {kept:>16}")


if __name__ == "__main__":
    sys.exit(main())
