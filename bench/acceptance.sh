#!/usr/bin/env bash
# Statistical acceptance of an engine change (bench/README.md, "Acceptance"): runs fig3a, fig3b
# and fig3c for several seeds with an old and a new flocsim binary, two runs at a time, then
# compares their statistics with bench/compare_engines.py. Trajectories are chaotic beyond a
# strain of ~1, so the engines are compared on statistics over seeds, not on trajectories.
#
#   bash bench/acceptance.sh OLD_FLOCSIM NEW_FLOCSIM OUT_DIR [options]
#     --strain S       strain of every run (default 200); --strain SCENE=S for one scene
#     --scenes LIST    scenes of scenes/ to compare (default "fig3a fig3b fig3c")
#     --order FILE     the runs to make, one "old|new SCENE SEED" per line, in this order
#                      (default: scene by scene, seed by seed, old and new side by side)
#     --seeds N        seeds 1..N (default 4)
#     --old-set K=V    scene override for the old engine's runs (repeatable)
#     --new-set K=V    scene override for the new engine's runs (repeatable), e.g. run.dt=3e-3
#     --jobs J         runs at a time (default 2)
#     --window A:B     strain window of the comparison (repeatable; default 20:S)
#     --records DIR    also keep each finished run's window statistics as DIR/old|new/SCENE_sSEED.json
#                      (compare_engines.py --summarize; the engine named by its binary's file
#                      name), so that seeds run in different sessions can be compared together
#
# Rerunning the same command resumes: finished runs are kept, interrupted ones continue from
# their last checkpoint (flocsim run --resume). A run the engine stops (exit 3, an instability)
# is marked failed, reported, and left out of the windows it does not reach.
set -euo pipefail

usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[[ $# -ge 3 ]] || usage
old=$(realpath "$1") new=$(realpath "$2") out=$3
shift 3
strain=200 seeds=4 jobs=2 scenes="fig3a fig3b fig3c" order="" records=""
declare -A scene_strain=()
old_set=() new_set=() windows=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --strain)
      if [[ $2 == *=* ]]; then scene_strain[${2%%=*}]=${2#*=}; else strain=$2; fi
      shift 2 ;;
    --scenes) scenes=$2; shift 2 ;;
    --order) order=$(realpath "$2"); shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --old-set) old_set+=(--set "$2"); shift 2 ;;
    --new-set) new_set+=(--set "$2"); shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --window) windows+=(--window "$2"); shift 2 ;;
    --records) records=$2; shift 2 ;;
    *) echo "acceptance.sh: unknown option $1" >&2; usage ;;
  esac
done
default_windows=${#windows[@]}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out/old" "$out/new" "$out/logs"

# One line per run: engine scene seed. The Fig. 3(a) runs (the slowest) first, so that the
# two at a time finish together.
jobs_file=$out/jobs.txt
if [[ -n $order ]]; then
  cp "$order" "$jobs_file"
else
  : >"$jobs_file"
  for scene in $scenes; do
    for seed in $(seq 1 "$seeds"); do
      for engine in old new; do echo "$engine $scene $seed" >>"$jobs_file"; done
    done
  done
fi
strain_of() { echo "${scene_strain[$1]:-$strain}"; }
strains=""
for scene in $scenes; do strains+="$scene=$(strain_of "$scene") "; done

run_one() {
  local engine=$1 scene=$2 seed=$3
  local bin=$old sets=("${old_set[@]+"${old_set[@]}"}")
  if [[ $engine == new ]]; then bin=$new; sets=("${new_set[@]+"${new_set[@]}"}"); fi
  local file=$out/$engine/${scene}_s$seed.h5 log=$out/logs/${engine}_${scene}_s$seed.log
  local run_strain=$strain entry
  for entry in $strains; do [[ ${entry%%=*} == "$scene" ]] && run_strain=${entry#*=}; done
  local args=(run "$here/scenes/$scene.toml" -o "$file" --quiet --set run.seed="$seed"
              --set run.strain="$run_strain" --set run.frame_every=1 --set render.snapshots=none
              "${sets[@]+"${sets[@]}"}")
  if [[ -e $file.done || -e $file.failed ]]; then return 0; fi
  local start=$SECONDS rc=0
  if [[ -e $file ]]; then "$bin" "${args[@]}" --resume >>"$log" 2>&1 || rc=$?
  else "$bin" "${args[@]}" >>"$log" 2>&1 || rc=$?; fi
  if [[ $rc -eq 3 ]]; then  # the engine stopped the run (instability): part of the comparison
    echo "$engine $scene seed $seed: failed (exit 3) after $((SECONDS - start)) s, see $log" |
      tee -a "$out/wall.txt"
    touch "$file.failed"
    return 0
  elif [[ $rc -ne 0 ]]; then
    echo "$engine $scene seed $seed: stopped (exit $rc), see $log" | tee -a "$out/wall.txt"
    return 255  # xargs stops starting runs; rerunning the command resumes
  fi
  echo "$engine $scene seed $seed: $((SECONDS - start)) s wall" | tee -a "$out/wall.txt"
  touch "$file.done"
}
export -f run_one
export old new out strain strains here
export old_set_text="${old_set[*]+"${old_set[*]}"}" new_set_text="${new_set[*]+"${new_set[*]}"}"
# Arrays do not cross into the xargs shells: they are rebuilt there from the exported text.
xargs -P "$jobs" -L 1 bash -c '
  read -r -a old_set <<<"$old_set_text"; read -r -a new_set <<<"$new_set_text"; run_one "$@"' _ \
  <"$jobs_file"

if [[ -n $records ]]; then
  for engine in old new; do
    bin=$old; [[ $engine == new ]] && bin=$new
    for scene in $scenes; do
      record_windows=("${windows[@]+"${windows[@]}"}")
      [[ $default_windows -gt 0 ]] || record_windows=(--window "20:$(strain_of "$scene")")
      for file in "$out/$engine/${scene}"_s*.h5; do
        [[ -e $file.done ]] || continue
        /usr/bin/python3 "$here/bench/compare_engines.py" --summarize "$file" --engine "$(basename "$bin")" \
          "${record_windows[@]}" --out "$records/$engine"
      done
    done
  done
fi

for scene in $scenes; do
  echo "== $scene =="
  scene_windows=("${windows[@]+"${windows[@]}"}")
  [[ $default_windows -gt 0 ]] || scene_windows=(--window "20:$(strain_of "$scene")")
  /usr/bin/python3 "$here/bench/compare_engines.py" --a "$out"/old/${scene}_s*.h5 \
    --b "$out"/new/${scene}_s*.h5 "${scene_windows[@]}" --label-a old --label-b new |
    tee "$out/$scene.md" || true
done
