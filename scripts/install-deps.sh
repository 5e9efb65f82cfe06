#!/usr/bin/env bash
# Installs the Debian packages nlocsm needs, only those that are missing.
set -euo pipefail

packages=(
  g++ cmake make pkg-config
  libeigen3-dev        # linear algebra (3x3 solves, eigen-decomposition)
  libcli11-dev         # command line
  nlohmann-json3-dev   # match-batch JSON / JSONL
  libyaml-cpp-dev      # map_server YAML
  libstb-dev           # PNG pictures
  libgtest-dev libgmock-dev  # tests
  libbenchmark-dev     # benchmarks
  python3-numpy        # ../shared/tools/eval_matches.py
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
