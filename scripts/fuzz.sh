#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz) with clang in build-fuzz/ and runs each on a copy of
# its seed corpus; exits non-zero on any finding.
#   scripts/fuzz.sh                  the fixed sequence: seed 1, a fixed number of inputs per
#                                    harness (what scripts/test.sh and CI run; the same code
#                                    always gets the same verdict)
#   scripts/fuzz.sh --random SECONDS a new random sequence for SECONDS per harness (exploring)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=fixed
seconds=120  # a cap on the fixed sequence, far above its ~30 s on the 2-core VM
if [ "${1:-}" = "--random" ]; then
  mode=random
  seconds="${2:-30}"
elif [ -n "${1:-}" ]; then
  echo "usage: scripts/fuzz.sh [--random SECONDS]" >&2
  exit 2
fi
cxx="$(command -v clang++-14 || command -v clang++)"
cc="$(command -v clang-14 || command -v clang)"
cmake -S . -B build-fuzz -DFLOCSIM_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" > /dev/null
cmake --build build-fuzz -j"$(nproc)" > /dev/null
# Inputs of the fixed sequence: the scene parser takes ~10 000 a second, the trajectory reader
# (a ~210 KB HDF5 file each) ~200.
declare -A fixed_runs=([scene]=200000 [trajectory]=6000)
for name in scene trajectory; do
  corpus="build-fuzz/corpus-$name"
  rm -rf "$corpus" && mkdir -p "$corpus" && cp tests/fuzz/corpus/"$name"/* "$corpus"/
  if [ "$mode" = fixed ]; then
    limits=(-seed=1 -runs="${fixed_runs[$name]}" -max_total_time="$seconds")
    echo "fuzz: ${name}_fuzzer, seed 1, ${fixed_runs[$name]} inputs"
  else
    limits=(-max_total_time="$seconds")
    echo "fuzz: ${name}_fuzzer, random seed, ${seconds} s"
  fi
  # detect_leaks=0: HDF5 keeps global state for the process's lifetime by design.
  log="build-fuzz/$name.log"
  status=0
  ASAN_OPTIONS=detect_leaks=0 build-fuzz/tests/fuzz/"${name}"_fuzzer "$corpus" "${limits[@]}" \
      -timeout=10 -rss_limit_mb=2048 -max_len=262144 \
      -artifact_prefix=build-fuzz/"$name"- -print_final_stats=1 > "$log" 2>&1 || status=$?
  grep -E 'Seed:|DONE|stat::number_of_executed_runs|SUMMARY|ERROR' "$log" || true
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$log"
    echo "fuzz: ${name}_fuzzer found a crash (input in build-fuzz/${name}-*)"
    exit 1
  fi
done
