#!/usr/bin/env bash
# Lints rtl/ as both tools read it: `verilator --lint-only -Wall` on the top of every
# configuration, then Yosys 0.23's parser and hierarchy check on the same files; the same for the
# units not (yet) in the top, on their own at the parameter sets listed below. Any warning fails.
#   scripts/lint-rtl.sh
set -euo pipefail
cd "$(dirname "$0")/.."
command -v verilator >/dev/null || { echo "lint-rtl: verilator not found (scripts/install-deps.sh)" >&2; exit 1; }
command -v yosys >/dev/null || { echo "lint-rtl: yosys not found (scripts/install-deps.sh)" >&2; exit 1; }

status=0
# verilator_clean NAME FILE TOP [-GNAME=VALUE ...]: Verilator's -Wall on FILE, any output fails.
verilator_clean() {
  local name=$1 file=$2 top=$3 out
  shift 3
  if out=$(verilator --lint-only -Wall -Irtl --top-module "$top" "$file" "$@" 2>&1) && [ -z "$out" ]; then
    echo "lint-rtl: verilator -Wall, $name: clean"
  else
    echo "$out"
    echo "lint-rtl: verilator -Wall, $name: FAILED" >&2
    status=1
  fi
}

# lint_top NAME TOP [NAME=VALUE ...]: both tools on rtl/TOP.sv with those parameter overrides.
lint_top() {
  local name=$1 top=$2 p out ys chparams=""
  shift 2
  local gflags=()
  for p in "$@"; do
    gflags+=("-G$p")
    chparams+=" -set ${p%%=*} ${p#*=}"
  done
  verilator_clean "$name" "rtl/$top.sv" "$top" "${gflags[@]}"
  ys="read_verilog -sv -Irtl $(ls rtl/*.sv | tr '\n' ' ');"
  [ -n "$chparams" ] && ys+=" chparam$chparams $top;"
  ys+=" hierarchy -check -top $top; proc;"
  if out=$(yosys -q -p "$ys" 2>&1) && ! grep -qi "warning\|error" <<<"$out"; then
    echo "lint-rtl: yosys read_verilog -sv + hierarchy -check, $name: clean"
  else
    echo "$out"
    echo "lint-rtl: yosys, $name: FAILED" >&2
    status=1
  fi
}

# Every configuration of rtl/configurations.txt: name, sim, synth, parameters.
while read -r name _ _ params; do
  case "$name" in ''|'#'*) continue ;; esac
  # shellcheck disable=SC2086  # the parameters are words
  lint_top "$name" nlocsm_accel $params
done <rtl/configurations.txt

# The whole-match unit's units on their own as well, at parameters the top does not use: a name
# and parameter overrides (the solve at the default widths and at the wide set its tests
# simulate; the search at the lane and bank counts its tests simulate; the fine lanes at 1, 2, 4).
while read -r name top params; do
  # shellcheck disable=SC2086
  lint_top "$name" "$top" $params
done <<'EOF_UNITS'
match_solver match_solver
match_solver-wide match_solver ENTRY_W=21 RHS_W=21 COORD_W=30 COORD_FRAC=14 ANGLE_W=25 ANGLE_FRAC=22
match_search match_search
match_search-lanes3 match_search SEARCH_LANES=3
match_search-lanes16 match_search SEARCH_LANES=16
match_search-banks4 match_search SEARCH_BANKS=4
match_search-banks2 match_search SEARCH_BANKS=2 SEARCH_LANES=1
fine_lanes-1 fine_lanes FINE_LANES=1
fine_lanes-2 fine_lanes FINE_LANES=2
fine_lanes-4 fine_lanes FINE_LANES=4
EOF_UNITS
# The fine lanes' test harness (tests/rtl/: the map memory with four read units).
verilator_clean tests/rtl/map_parity_harness.sv tests/rtl/map_parity_harness.sv map_parity_harness
exit $status
