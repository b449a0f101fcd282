#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds flocsim and runs every test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
# The fixed libFuzzer sequence of the scene parser and the trajectory reader (clang from install-deps).
if command -v clang++-14 > /dev/null; then bash scripts/fuzz.sh; fi
