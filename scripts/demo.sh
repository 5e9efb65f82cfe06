#!/usr/bin/env bash
# Quick start: install what is missing, build in Release, run the demo (writes nlocsm-demo.png).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
./build/release/nlocsm demo --out nlocsm-demo.png
