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
  libceres-dev         # pose-graph optimisation (nlocsm slam's loop closure)
  python3-numpy        # ../shared/tools/eval_matches.py, the Python module's arrays
  python3-dev pybind11-dev  # the Python module (python/)
  python3-pytest       # the Python module's tests
  clang libclang-rt-14-dev  # libFuzzer with ASan/UBSan (fuzz/, scripts/fuzz.sh)
  verilator zlib1g-dev # RTL simulation of rtl/ (its FST waveforms need zlib)
  yosys                # RTL synthesis (scripts/synth.sh) and the second RTL parser in CI
  nextpnr-ice40 fpga-icestorm  # iCE40 place and route, timing (scripts/synth-ice40.sh)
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
