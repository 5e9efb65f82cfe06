#!/usr/bin/env bash
# Xilinx 7-series resources and LUT levels of one module of rtl/ on its own (e.g. match_solver,
# which no configuration of the top instantiates yet): scripts/synth.sh --top MODULE.
#   scripts/synth-unit.sh MODULE [--param NAME=VALUE ...] [--json] [--out DIR]
set -euo pipefail
top="${1:?usage: scripts/synth-unit.sh MODULE [--param NAME=VALUE ...] [--json] [--out DIR]}"
shift
exec "$(dirname "$0")/synth.sh" --top "$top" "$@"
