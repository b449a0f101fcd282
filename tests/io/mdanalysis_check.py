#!/usr/bin/python3
"""MDAnalysis (Debian's python3-mdanalysis) reads a fresh flocsim trajectory as flocsim does.

usage: mdanalysis_check.py FLOCSIM LE_PAIRS SCENE

Runs a short shear of SCENE, then checks with MDAnalysis' H5MD reader:
  - the frame count and every segment position equal flocsim's reader (le_pairs);
  - MDAnalysis' own minimum-image distance (lib.distances.calc_bonds with the file's box, the
    Lees–Edwards image lattice of each frame) equals flocsim's for pairs across the sheared
    face whose distance the tilt changes.
MDAnalysis holds positions and boxes in float32: in a 225 b box the differences seen are up to
1e-5 b for coordinates and 3e-5 b for distances, so both comparisons allow 3e-3 b, about 100x;
a wrong image is off by more than 0.05 side = 11 b.
"""
import os
import subprocess
import sys
import tempfile
import warnings

import numpy as np

warnings.simplefilter("ignore", DeprecationWarning)
import MDAnalysis as mda  # noqa: E402
from MDAnalysis.lib.distances import calc_bonds  # noqa: E402

TOLERANCE = 3e-3  # [b], see above


def main():
    flocsim, le_pairs, scene = sys.argv[1:4]
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "fresh.h5")
        # Strain 0.6 in frames of 0.1: Lees–Edwards offsets from 0 to 0.6 of the side.
        subprocess.run([flocsim, "run", scene, "-o", path, "-q",
                        "--set", "run.strain=0.6", "--set", "run.frame_every=0.1",
                        "--set", "run.checkpoint_every=0.3", "--set", "analysis.from_strain=0.3",
                        "--set", 'render.snapshots="none"'],
                       check=True, stdout=subprocess.DEVNULL)
        out = subprocess.run([le_pairs, path], check=True, capture_output=True, text=True).stdout
        lines = [line.split() for line in out.splitlines()]
        frames, segments = int(lines[0][1]), int(lines[0][3])
        positions = np.zeros((frames, segments, 3))
        pairs = []
        for f in lines[1:]:
            if f[0] == "position":
                positions[int(f[1]), int(f[2])] = [float(x) for x in f[3:6]]
            else:
                pairs.append((int(f[1]), int(f[2]), int(f[3]), float(f[4])))

        # Lengths in b and time in strain are reduced units, which MDAnalysis cannot convert.
        u = mda.Universe.empty(segments).load_new(path, format="H5MD", convert_units=False)
        print(f"MDAnalysis {mda.__version__}: {len(u.trajectory)} frames of {u.atoms.n_atoms} "
              f"segments; flocsim: {frames} frames of {segments}")
        assert len(u.trajectory) == frames, "frame count"

        worst_position = 0.0
        worst_distance = 0.0
        tilted_frames = set()
        for ts in u.trajectory:
            k = ts.frame
            worst_position = max(worst_position, np.abs(ts.positions - positions[k]).max())
            mine = [p for p in pairs if p[0] == k]
            if not mine:
                continue
            i = [p[1] for p in mine]
            j = [p[2] for p in mine]
            d_flocsim = np.array([p[3] for p in mine])
            d_mda = calc_bonds(ts.positions[i], ts.positions[j], box=ts.dimensions)
            worst_distance = max(worst_distance, np.abs(d_mda - d_flocsim).max())
            tilted_frames.add(k)
            print(f"  frame {k}: box {np.round(ts.dimensions, 3).tolist()}, {len(mine)} pairs "
                  f"across the sheared face, max |d_MDAnalysis - d_flocsim| = "
                  f"{np.abs(d_mda - d_flocsim).max():.2e} b")
        print(f"max |position difference| {worst_position:.2e} b over {frames} frames; "
              f"max |distance difference| {worst_distance:.2e} b over {len(pairs)} pairs")
        assert worst_position < TOLERANCE, "positions differ"
        assert len(tilted_frames) >= 3 and len(pairs) >= 30, \
            f"too few pairs where the tilt matters ({len(pairs)} in {len(tilted_frames)} frames)"
        assert worst_distance < TOLERANCE, "MDAnalysis' minimum image differs from flocsim's"
        print("OK")


if __name__ == "__main__":
    main()
