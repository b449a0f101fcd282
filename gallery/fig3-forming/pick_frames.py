#!/usr/bin/python3
"""Prints the indices of 8 frames of a run for its contact sheet, from its `flocsim analyze
--json` (the frame strains of floc_series): those nearest strain 0, 10, 30, 60 and 100, then
three spread evenly between 100 and the last frame (fewer distinct ones for a short run).

  /usr/bin/python3 gallery/fig3-forming/pick_frames.py forming.json   ->  0,2,6,12,20,...
"""
import json
import sys


def main():
    strains = [row[0] for row in json.load(open(sys.argv[1]))["floc_series"]]
    last = strains[-1]
    targets = [0, 10, 30, 60, 100]
    targets += [100 + (last - 100) * k / 3 for k in (1, 2, 3)] if last > 100 else [last] * 3
    picks = []
    for t in targets:
        k = min(range(len(strains)), key=lambda i: abs(strains[i] - t))
        if k not in picks:
            picks.append(k)
    print(",".join(str(k) for k in sorted(picks)))


if __name__ == "__main__":
    main()
