#!/usr/bin/env bash
# Quick start: install what the nlocsm executable needs, build it alone in Release, run the demo
# (writes nlocsm-demo.png). The tests, benchmarks, RTL models, Python module and ROS parts are
# scripts/test.sh's: a first build here configures them off, and test.sh turns them on in the
# same build folder (the objects built here are reused).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --demo
if [ ! -f build/release/CMakeCache.txt ]; then
  cmake --preset release -DNLOCSM_BUILD_TESTS=OFF -DNLOCSM_BUILD_BENCHMARKS=OFF \
    -DNLOCSM_BUILD_RTL=OFF -DNLOCSM_BUILD_PYTHON=OFF -DNLOCSM_BUILD_ROS=OFF >/dev/null
fi
cmake --build build/release --target nlocsm -j "$(nproc)"
./build/release/nlocsm demo --out nlocsm-demo.png
