#!/usr/bin/env bash
# Xilinx 7-series resource and logic-depth estimate of the accelerator (rtl/nlocsm_accel.sv):
# Yosys synth_xilinx -family xc7, then scripts/synth_report.py over the JSON netlist.
# Run scripts/synth.sh --help for the method.
set -euo pipefail

# Configurations: rtl/configurations.txt (a name, two marks, then overrides of nlocsm_accel's
# parameters; none: the defaults, which are the paper's); --param adds overrides on top.
TOP=nlocsm_accel
PYTHON=/usr/bin/python3

usage() {
  cat <<EOF
usage: scripts/synth.sh [--config NAME | --top MODULE] [--param NAME=VALUE ...] [--json] [--out DIR]

--top MODULE synthesises one module of rtl/ on its own (e.g. match_solver, a unit of the
configuration wide), its ports standing for registers outside it; --param then overrides that
module's parameters.

Synthesises $TOP with Yosys (synth_xilinx -family xc7 -noiopad: an IP block inside the
Zynq, its AXI ports go to the interconnect, not to pins) and reports:
  LUT      LUT1..LUT6 + INV + SRL16E/SRLC32E + LUT RAM. Yosys keeps inverters as INV cells,
           which Vivado folds into LUTs; they are counted as LUTs here. SRLs and LUT RAM count
           as LUTs, as Vivado's "LUT as memory" does. (Vivado may also pack two small LUTs into
           one LUT6 site, so its count can come out lower.)
  FF       FDRE + FDSE + FDCE + FDPE.
  DSP      DSP48E1.
  BRAM     RAMB36E1 x 4.5 KB (36 Kbit) + RAMB18E1 x 2.25 KB, the paper's convention (297 KB =
           66 RAMB36).
  per unit the same for each instance of the top (u_axil ... u_mac), the cells of its
           submodules (fx_*, delay_line, map memories) included.
  logic levels
           A clock proxy: Yosys has no 7-series timing model. On the flattened netlist, the
           largest number of LUT1..6 on any register-to-register path. Start and end points:
           flip-flops, block RAM ports (synchronous), DSP48E1 ports behind a DSP register, SRLs.
           CARRY4, MUXF7/8 and unregistered DSP48E1 stages are traversed but counted apart
           (the path's CARRY4, MUXF and DSP stages are printed with it); INV counts 0 (Vivado
           absorbs it); a CARRY4 output bit depends only on its own and lower bits. Also
           printed: Vivado's "Logic Levels" convention (every LUT, CARRY4, MUXF, DSP stage
           counts 1), the path through the most unregistered DSP stages, the longest CARRY4
           chain, and paths from/to the AXI ports.

Configurations (--config, default paper):
$(rtl_configurations | sed '/^$/d; s/^/  /')
--top MODULE synthesises another module of rtl/ on its own instead of $TOP (e.g. match_search,
           the whole-match unit's search), at its parameters' defaults and the --param
           overrides; the configurations are $TOP's and do not apply (report: out/synth/MODULE).
--param NAME=VALUE overrides any parameter of the top (repeatable, last one wins).
--json     print one JSON object (keys lut, ff, dsp, bram_kb, logic_levels, config, ramb36,
           ramb18, carry4, units, yosys_version, seconds, ...) instead of the summary.
--out DIR  logs, Yosys script, netlist JSON and report (default out/synth/CONFIG).

Multipliers with a constant operand are kept out of DSP48E1s (a Yosys 0.23 DSP-packing bug
otherwise deletes the CORDIC once CORDIC_ITERATIONS >= 16; see the comment in the script).

Fails (non-zero) on any Yosys error, an unknown configuration or parameter, a parameter set
the RTL rejects (exit 1 or 2), or a netlist in which a unit of the top has been synthesised
away (exit 3). Yosys warnings are split into those about our RTL (listed) and those from
Yosys's own block RAM techmap templates (counted only). A run takes 25-30 s of CPU (about
45 s wall on a loaded 2-core machine); "seconds" in the JSON is the wall time, also given
as yosys_cpu_seconds.
EOF
}

cd "$(dirname "$0")/.."
# shellcheck source=scripts/rtl_params.sh
. scripts/rtl_params.sh
config=paper
unit=""
out=""
json=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config="${2:?--config needs a name}"; shift 2 ;;
    --config=*) config="${1#*=}"; shift ;;
    --top) unit="${2:?--top needs a module}"; shift 2 ;;
    --top=*) unit="${1#*=}"; shift ;;
    --param) extra+=("${2:?--param needs NAME=VALUE}"); shift 2 ;;
    --param=*) extra+=("${1#*=}"); shift ;;
    --json) json=1; shift ;;
    --out) out="${2:?--out needs a directory}"; shift 2 ;;
    --out=*) out="${1#*=}"; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "synth.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

if [ -n "$unit" ]; then
  [ -f "rtl/$unit.sv" ] || { echo "synth.sh: no rtl/$unit.sv" >&2; exit 2; }
  TOP=$unit
  config=$unit
  params=("${extra[@]+"${extra[@]}"}")
else
  rtl_configuration synth.sh "$config"
  params+=("${extra[@]+"${extra[@]}"}")
fi

rtl_params synth.sh "$TOP" "${params[@]+"${params[@]}"}"

label=$(rtl_label "$config" "${extra[@]+"${extra[@]}"}")
out=${out:-out/synth/$(echo "$label" | tr '=+' '-_')}
mkdir -p "$out"

sources=(rtl/*.sv)
{
  echo "# generated by scripts/synth.sh --config $label"
  echo "read_verilog -sv ${sources[*]}"
  [ -z "$chparam" ] || echo "chparam$chparam $TOP"
  echo "hierarchy -check -top $TOP"
  # A module whose parameters chparam set can come out of hierarchy as \$paramod\NAME\...
  # (when hierarchy reprocesses it, as it does match_search): the top keeps its name.
  echo "rename -top $TOP"
  echo "synth_xilinx -family xc7 -top $TOP -noiopad -run :map_dsp"
  # Yosys 0.23 workaround: a multiply by a constant whose other operand is a counter (the
  # CORDIC's table index step * ZW once step has 5 bits, ITERATIONS >= 16) goes to a DSP48E1,
  # and xilinx_dsp then folds the counter's register and incrementer into the DSP's A register
  # and pre-adder but leaves the counter's own flip-flops reading the deleted adder: the counter
  # and everything after it collapse to constants. Multiplies with a constant operand stay in
  # LUTs (shift-and-add); map_dsp turns \$__soft_mul back into \$mul.
  echo "select -set mul_var_a t:\$mul %ci1:+[A] t:\$mul %d %co1:+[A] t:\$mul %i"
  echo "select -set mul_var_b t:\$mul %ci1:+[B] t:\$mul %d %co1:+[B] t:\$mul %i"
  echo "chtype -set \$__soft_mul t:\$mul @mul_var_a @mul_var_b %i %d"
  echo "synth_xilinx -family xc7 -top $TOP -noiopad -run map_dsp:"
  echo "tee -q -o $out/stat.txt stat -tech xilinx"
  echo "write_json $out/netlist.json"
} >"$out/synth.ys"

version=$(yosys -V)
# Which RTL the numbers belong to: rtl/ changes under active development.
rtl_state="$(cat rtl/*.sv | sha256sum | cut -c1-16) (rtl/*.sv sha256)"
if rev=$(git rev-parse --short HEAD 2>/dev/null); then
  changed=$(git status --porcelain -- rtl | wc -l)
  rtl_state+=", commit $rev"
  [ "$changed" = 0 ] || rtl_state+=" + $changed uncommitted rtl/ change(s)"
fi
# Wall and CPU time: CI machines are shared, the CPU time is the steadier number.
TIMEFORMAT='%R %U %S'
status=0
{ time yosys -q -l "$out/yosys.log" -s "$out/synth.ys" >"$out/yosys.stdout" 2>&1; } 2>"$out/time.txt" || status=$?
yosys_check synth.sh "$label" "$out/yosys.log" "$status"
read -r seconds user sys <"$out/time.txt"
cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.1f", u + s }')

"$PYTHON" scripts/synth_report.py analyse "$out/netlist.json" --top "$TOP" --log "$out/yosys.log" \
  --config "$config" "${overrides[@]+"${overrides[@]}"}" --yosys-version "$version" --rtl "$rtl_state" \
  --yosys-seconds "$seconds" --yosys-cpu-seconds "$cpu" >"$out/report.json"
"$PYTHON" scripts/synth_report.py text "$out/report.json" >"$out/report.txt"

# A unit left without logic means a miscompiled netlist, not a small design: numbers unusable.
suspect=$("$PYTHON" -c 'import json, sys
for x in json.load(open(sys.argv[1]))["sanity"]: print(x)' "$out/report.json")

if [ "$json" = 1 ]; then
  cat "$out/report.json"
  # Our RTL's warnings also go to stderr, so that they show next to the JSON.
  "$PYTHON" -c 'import json, sys
w = json.load(open(sys.argv[1]))["warnings"]["rtl"]
for x in w: print("synth.sh: Yosys warning from our RTL: " + x, file=sys.stderr)' "$out/report.json"
else
  cat "$out/report.txt"
  echo "  (logs, netlist and report.json in $out)"
fi
if [ -n "$suspect" ]; then
  echo "synth.sh: suspect netlist ($label): $suspect" >&2
  exit 3
fi
