#!/usr/bin/env bash
# The paper's Fig. 13 and Sec. 3.6 as flocsim reproduces them: isotropic, pin-jointed and
# anisotropic ball-jointed fibers at (5, 75, 20, theta_eq 0.6, phi_eq 0, mu_kin 0).
#   1. runs sweeps/fig13_joints.toml (6 cases, 2 seeds each, strain 1500 in a 2 L box; a stopped
#      sweep resumes where it was),
#   2. plots g(r) per case (g_r.png, Fig. 13),
#   3. writes summary.json: every case with its verdict, g(0.01L), g over 0.02-0.2 L, <n_c> and
#      wall time, then the claims beside the paper's statements,
#   4. draws the last frame of each case's first run in three views (last_frame_<case>.png).
# Runs go to runs/fig13_joints (not in git). Usage: bash gallery/fig13-joints/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig13-joints}
DIR=${DIR:-runs/fig13_joints}
[ -x "$FLOCSIM" ] || { echo "fig13-joints: build flocsim first (README.md)" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/fig13_joints.toml -o "$DIR" --cores "${CORES:-2}"
echo "fig13-joints: sweep done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/fig13-joints/plot_fig13.py "$DIR" --out "$OUT" --render "$FLOCSIM"
