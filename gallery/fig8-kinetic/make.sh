#!/usr/bin/env bash
# The paper's Fig. 8 and Sec. 3.4 as flocsim reproduces them: kinetic friction at (N_seg, r_p,
# nL^3, S_eff, theta_eq, phi_eq) = (5, 75, 20, 0.05, 0.6, 0).
#   1. runs sweeps/fig8_kinetic.toml ((mu_stat, mu_kin) = (20, 0), (20, 20), (1, 0), (1, 1),
#      (20, 200), and (20, 200) again with the stable form of the sliding law, 2 seeds each) and sweeps/fig8_mu_min.toml (a bisection on mu_stat at mu_kin = 0,
#      2 seeds a point), each run to strain 1500 in a 2 L box; a stopped sweep resumes where it was,
#   2. plots g(r) per pair (g_r.png, Fig. 8) and <n_c> against strain (n_c.png),
#   3. writes summary.json: every point with its verdict, g(0.01L), g over 0.02-0.2 L, <n_c> and
#      wall time, mu_min's bracket, then the claims beside the paper's statements.
# Runs go to runs/fig8_kinetic and runs/fig8_mu_min (not in git). MU_MIN=skip leaves the bisection
# out (its claim is then undecided).
# Usage: bash gallery/fig8-kinetic/make.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOCSIM=${FLOCSIM:-./build/flocsim}
OUT=${OUT:-gallery/fig8-kinetic}
DIR=${DIR:-runs/fig8_kinetic}
DIR_MU=${DIR_MU:-runs/fig8_mu_min}
[ -x "$FLOCSIM" ] || { echo "fig8-kinetic: build flocsim first (README.md)" >&2; exit 2; }
start=$(date +%s)
"$FLOCSIM" sweep run sweeps/fig8_kinetic.toml -o "$DIR" --cores "${CORES:-2}"
if [ "${MU_MIN:-run}" != skip ]; then
  "$FLOCSIM" sweep run sweeps/fig8_mu_min.toml -o "$DIR_MU" --cores "${CORES:-2}"
fi
echo "fig8-kinetic: sweeps done in $(( $(date +%s) - start )) s (a resumed sweep counts this part only)"
/usr/bin/python3 gallery/fig8-kinetic/plot_fig8.py "$DIR" --mu-min "$DIR_MU" --out "$OUT"
