#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz) with clang in build-fuzz/ and runs each for
# SECONDS seconds (default 30) on a copy of its seed corpus; exits non-zero on any finding.
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
cxx="$(command -v clang++-14 || command -v clang++)"
cc="$(command -v clang-14 || command -v clang)"
cmake -S . -B build-fuzz -DFLOCSIM_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" > /dev/null
cmake --build build-fuzz -j"$(nproc)" > /dev/null
for name in scene trajectory; do
  corpus="build-fuzz/corpus-$name"
  rm -rf "$corpus" && mkdir -p "$corpus" && cp tests/fuzz/corpus/"$name"/* "$corpus"/
  echo "fuzz: ${name}_fuzzer for ${seconds} s"
  # detect_leaks=0: HDF5 keeps global state for the process's lifetime by design.
  log="build-fuzz/$name.log"
  status=0
  ASAN_OPTIONS=detect_leaks=0 build-fuzz/tests/fuzz/"${name}"_fuzzer "$corpus" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=262144 \
      -artifact_prefix=build-fuzz/"$name"- -print_final_stats=1 > "$log" 2>&1 || status=$?
  grep -E 'DONE|stat::number_of_executed_runs|SUMMARY|ERROR' "$log" || true
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$log"
    echo "fuzz: ${name}_fuzzer found a crash (input in build-fuzz/${name}-*)"
    exit 1
  fi
done
