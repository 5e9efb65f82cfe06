#!/usr/bin/env bash
# Lints rtl/ as both tools read it: `verilator --lint-only -Wall` on the top of every
# configuration, then Yosys 0.23's parser and hierarchy check on the same files. Any warning fails.
#   scripts/lint-rtl.sh
set -euo pipefail
cd "$(dirname "$0")/.."
command -v verilator >/dev/null || { echo "lint-rtl: verilator not found (scripts/install-deps.sh)" >&2; exit 1; }
command -v yosys >/dev/null || { echo "lint-rtl: yosys not found (scripts/install-deps.sh)" >&2; exit 1; }

# Every configuration of rtl/configurations.txt: name, sim, synth, parameters.
status=0
while read -r name _ _ params; do
  case "$name" in ''|'#'*) continue ;; esac
  gflags=()
  chparams=""
  for p in $params; do
    gflags+=("-G$p")
    chparams+=" -set ${p%%=*} ${p#*=}"
  done
  if out=$(verilator --lint-only -Wall -Irtl --top-module nlocsm_accel rtl/nlocsm_accel.sv "${gflags[@]}" 2>&1) && [ -z "$out" ]; then
    echo "lint-rtl: verilator -Wall, $name: clean"
  else
    echo "$out"
    echo "lint-rtl: verilator -Wall, $name: FAILED" >&2
    status=1
  fi
  ys="read_verilog -sv -Irtl $(ls rtl/*.sv | tr '\n' ' ');"
  [ -n "$chparams" ] && ys+=" chparam$chparams nlocsm_accel;"
  ys+=" hierarchy -check -top nlocsm_accel; proc;"
  if out=$(yosys -q -p "$ys" 2>&1) && ! grep -qi "warning\|error" <<<"$out"; then
    echo "lint-rtl: yosys read_verilog -sv + hierarchy -check, $name: clean"
  else
    echo "$out"
    echo "lint-rtl: yosys, $name: FAILED" >&2
    status=1
  fi
done <rtl/configurations.txt

# Units that no configuration of the top instantiates yet, as their own tops: a name and
# parameter overrides (the whole-match unit's solve at the default widths and at the wide set
# its tests simulate).
while read -r name top params; do
  gflags=()
  chparams=""
  for p in $params; do
    gflags+=("-G$p")
    chparams+=" -set ${p%%=*} ${p#*=}"
  done
  if out=$(verilator --lint-only -Wall -Irtl --top-module "$top" "rtl/$top.sv" "${gflags[@]}" 2>&1) && [ -z "$out" ]; then
    echo "lint-rtl: verilator -Wall, $name: clean"
  else
    echo "$out"
    echo "lint-rtl: verilator -Wall, $name: FAILED" >&2
    status=1
  fi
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
done <<'EOF_UNITS'
match_solver match_solver
match_solver-wide match_solver ENTRY_W=21 RHS_W=21 COORD_W=30 COORD_FRAC=14 ANGLE_W=25 ANGLE_FRAC=22
fine_lanes-1 fine_lanes FINE_LANES=1
fine_lanes-2 fine_lanes FINE_LANES=2
fine_lanes-4 fine_lanes FINE_LANES=4
EOF_UNITS
# The fine lanes' test harness (tests/rtl/: the map memory with four read units).
if out=$(verilator --lint-only -Wall -Irtl --top-module map_parity_harness tests/rtl/map_parity_harness.sv 2>&1) && [ -z "$out" ]; then
  echo "lint-rtl: verilator -Wall, tests/rtl/map_parity_harness.sv: clean"
else
  echo "$out"
  echo "lint-rtl: verilator -Wall, tests/rtl/map_parity_harness.sv: FAILED" >&2
  status=1
fi
exit $status
