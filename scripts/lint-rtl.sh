#!/usr/bin/env bash
# Lints rtl/ as both tools read it: `verilator --lint-only -Wall` on the top of every
# configuration, then Yosys 0.23's parser and hierarchy check on the same files; the same for the
# units not (yet) in the top, on their own at the parameter sets listed below. Any warning fails.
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

# Units linted on their own: the module, then its parameter overrides (none: the defaults).
while read -r top params; do
  gflags=()
  chparams=""
  for p in $params; do
    gflags+=("-G$p")
    chparams+=" -set ${p%%=*} ${p#*=}"
  done
  name="$top${params:+ $params}"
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
done <<'EOF'
match_search
match_search SEARCH_LANES=3
match_search SEARCH_LANES=16
match_search SEARCH_BANKS=4
match_search SEARCH_BANKS=2 SEARCH_LANES=1
EOF
exit $status
