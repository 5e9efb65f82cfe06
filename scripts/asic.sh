#!/usr/bin/env bash
# The accelerator as an ASIC: Yosys to standard cells, SRAM macros for the memories, OpenSTA timing
# and power with the switching activity of a gate-level simulation of one real frame, and the
# paper's Table 4 (65 nm) beside it. Run scripts/asic.sh --help for the method.
set -euo pipefail

TOP=nlocsm_accel
PYTHON=/usr/bin/python3
PDK=${NLOCSM_PDK_DIR:-$(dirname "$0")/../../shared/pdk}
CASES=${NLOCSM_CASES_DIR:-$(dirname "$0")/../../shared/cases}

usage() {
  cat <<EOF2
usage: scripts/asic.sh [--config NAME] [--lib sky130|nangate45|osu018] [--clock-ns T]
                       [--param NAME=VALUE ...] [--case DIR] [--scan N] [--no-power]
                       [--mapper direct|abc] [--json] [--out DIR]

Synthesis   Yosys: the top's units kept as modules (u_axil ... u_mac; their submodules
            flattened into them), memories inferred (memory -nomap) and mapped by memory_libmap
            onto SRAM macros of their exact shape (asic/sram_shapes.py), which stay black boxes;
            then synth to Yosys's simple gates, dfflibmap, and the gates to library cells:
            --mapper direct (default): each gate onto the smallest cell of its function
            (asic/gate_cells.py), the netlist the gate-level tests verify, one to one, then
            buffer trees on nets of more than 12 inputs (asic/fanout_buffers.py);
            --mapper abc: abc -liberty with a delay-targeted script (asic/abc_map.script.in,
            target = the clock), smaller and faster, but Yosys 0.23's ABC maps this design to
            non-equivalent netlists (docs/asic.md), so its power frame fails the model check.
            Then tie cells (hilomap), setundef -zero.
            Libraries: sky130 = sky130_fd_sc_hd tt 25 C 1.80 V (lpflow/probe/clkdlybuf/dlygate/
            dlymetal cells dont_use), nangate45 = NanGate FreePDK45 typical 1.10 V, osu018 =
            Debian's qflow OSU 0.18 um library 1.8 V (no tie cells: constants stay constants).
Memories    Macro figures from published OpenRAM sky130 macros, tiled and scaled to other
            nodes (asic/sram_model.py states the source and the rules); Liberty timing stubs
            for OpenSTA (access time, setup 0, area, leakage); the macro's minimum period
            bounds fmax.
Area        um^2 from the Liberty areas and NAND2 equivalents (the library's smallest NAND2:
            sky130 nand2_1 3.7536, NanGate NAND2_X1 0.798, osu018 NAND2X1 24 um^2), per unit of
            the top and in total; memory apart.
Timing      OpenSTA 2.0.17 on the flattened netlist under the script's SDC: one clock of
            --clock-ns (default 10), inputs and outputs delayed by 20 % of the period (the
            AXI interconnect's share), input transition 0.1 ns, outputs loaded by 10 fF,
            wire load: sky130 "Small", nangate45 "5K_hvratio_1_1", osu018 none. Worst setup
            slack, fmax = 1 / (period - slack) (and at most 1 / the macros' minimum period),
            the critical path cell by cell.
Power       OpenSTA's power with every driver pin's activity and duty taken from a Verilator
            simulation of the library-mapped netlist (cells as their Liberty functions, memories
            as behavioural models) running one frame: the first scan of --case (default
            intel-odom) matched on its map through the project's driver (paper profile), toggles
            counted per net bit every clock. With the match unit (wide) the map is resident:
            the scan's match uploads it and the next scan's match is the frame, counted alone;
            and a second frame with the full-grid profile follows (frame-full-grid.json). The
            frame's score, H, K and CYCLES are checked against the C++ model's. Memory energy:
            the simulated accesses x the model's energy per access, plus its leakage.
            --no-power skips the simulation (timing and area only).
65 nm       Table 4 of the paper beside this design scaled to 65 nm at 1.08 V with Stillmaker
            and Baas (2017) (asic/node_scaling.py).

Configurations (--config, default paper):
$(rtl_configurations | sed '/^$/d; s/^/  /')
--param NAME=VALUE overrides any parameter of $TOP (repeatable).
--json     one JSON object on stdout instead of the summary.
--out DIR  everything the run writes (default out/asic/CONFIG-LIB).
Needs: yosys, sta (opensta), verilator, cmake, g++, the project's build dependencies, and
$PDK (sky130, nangate45). Exit status: 0 done, 1 a tool failed, 2 bad arguments, 3 a unit of the
top synthesised away, 4 the gate-level frame differs from the model.
EOF2
}

cd "$(dirname "$0")/.."
# shellcheck source=scripts/rtl_params.sh
. scripts/rtl_params.sh
# shellcheck source=asic/liberty.sh
. asic/liberty.sh
ROOT=$PWD
config=paper
lib=sky130
clock_ns=10
json=0
out=""
power=1
mapper=direct
case_dir=$CASES/intel-odom
scan=1
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config="${2:?--config needs a name}"; shift 2 ;;
    --lib) lib="${2:?--lib needs a name}"; shift 2 ;;
    --clock-ns) clock_ns="${2:?--clock-ns needs a period}"; shift 2 ;;
    --param) extra+=("${2:?--param needs NAME=VALUE}"); shift 2 ;;
    --case) case_dir="${2:?--case needs a directory}"; shift 2 ;;
    --scan) scan="${2:?--scan needs a line number}"; shift 2 ;;
    --no-power) power=0; shift ;;
    --mapper) mapper="${2:?--mapper needs direct or abc}"; shift 2 ;;
    --json) json=1; shift ;;
    --out) out="${2:?--out needs a directory}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "asic.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
rtl_configuration asic.sh "$config"
case "$lib" in
  # abc's view of a unit's ports (units are mapped one by one): inputs driven by a 2x buffer,
  # outputs loaded as if by about 16 gate inputs, so that abc buffers the strobes that leave a
  # unit for many others (the slot-end pulse reaches every datapath unit).
  sky130) nand2=sky130_fd_sc_hd__nand2_1; wireload=Small; drive=sky130_fd_sc_hd__buf_2; port_load=0.04
          fanout_buffer=sky130_fd_sc_hd__buf_4:A:X
          tie="-hicell sky130_fd_sc_hd__conb_1 HI -locell sky130_fd_sc_hd__conb_1 LO" ;;
  nangate45) nand2=NAND2_X1; wireload=5K_hvratio_1_1; drive=BUF_X2; port_load=25; tie="-hicell LOGIC1_X1 Z -locell LOGIC0_X1 Z"
             fanout_buffer=BUF_X4:A:Z ;;
  osu018) nand2=NAND2X1; wireload=""; tie=""; drive=BUFX2; port_load=0.15; fanout_buffer=BUFX4:A:Y ;;
  *) echo "asic.sh: unknown library '$lib'; known: sky130 nangate45 osu018" >&2; exit 2 ;;
esac
if ! [[ "$clock_ns" =~ ^[0-9]+(\.[0-9]+)?$ ]] || ! awk -v t="$clock_ns" 'BEGIN { exit !(t >= 0.5 && t <= 1000) }'; then
  echo "asic.sh: --clock-ns wants a period in ns between 0.5 and 1000, got '$clock_ns'" >&2
  exit 2
fi
case "$mapper" in
  direct|abc) ;;
  *) echo "asic.sh: unknown --mapper '$mapper'; known: direct abc" >&2; exit 2 ;;
esac
if ! [[ "$scan" =~ ^[1-9][0-9]*$ ]]; then
  echo "asic.sh: --scan wants a line number (1, 2, ...), got '$scan'" >&2; exit 2
fi
if [ "$power" = 1 ] && [ ! -f "$case_dir/scans.jsonl" ]; then
  echo "asic.sh: no case at '$case_dir' (map.yaml, scans.jsonl; see --case)" >&2; exit 2
fi
params+=("${extra[@]+"${extra[@]}"}")
rtl_params asic.sh "$TOP" "${params[@]+"${params[@]}"}"
label=$(rtl_label "$config" "${extra[@]+"${extra[@]}"}")
out=${out:-out/asic/$(echo "$label" | tr '=+' '-_')-$lib$([ "$mapper" = direct ] || echo "-$mapper")}
mkdir -p "$out"
out=$(cd "$out" && pwd)
t_start=$(date +%s.%N)
log() { [ "$json" = 1 ] || echo "asic.sh: $*"; }
fail() { echo "asic.sh: $*" >&2; exit "${2:-1}"; }
# The frame and its power are step 4's (asic_report.py reports them when present): none left
# from an earlier run in this directory.
rm -f "$out"/frame.json "$out"/power.json "$out"/frame-*.json "$out"/power-*.json

# --- the Liberty files, decompressed into the out directory (Yosys and sta read plain files)
why=$(asic_liberty "$lib" "$out") || fail "$why" 2
yosys_lib=$out/cells_yosys.lib

yosys_run() {  # yosys_run NAME: runs $out/NAME.ys, log in $out/NAME.log
  local status=0
  nice yosys -q -l "$out/$1.log" -s "$out/$1.ys" >"$out/$1.stdout" 2>&1 || status=$?
  yosys_check asic.sh "$1" "$out/$1.log" "$status"
}

# --- 1. elaborate, infer memories, map them onto macros of their exact shape
log "synthesis ($label, $lib, ${clock_ns} ns)"
{
  echo "read_verilog -sv $(ls rtl/*.sv | tr '\n' ' ')"
  [ -z "$chparam" ] || echo "chparam$chparam $TOP"
  echo "hierarchy -check -top $TOP"
  echo "synth -top $TOP -run :fine"
  echo "tee -q -o $out/memories.txt dump t:\$mem_v2"
  echo "write_rtlil $out/coarse.il"
} >"$out/elaborate.ys"
yosys_run elaborate
"$PYTHON" asic/sram_shapes.py memories "$out/memories.txt" >"$out/memories.json"
"$PYTHON" asic/sram_shapes.py libmap "$out/memories.json" >"$out/sram_libmap.txt"
{
  echo "read_rtlil $out/coarse.il"
  echo "memory_libmap -lib $out/sram_libmap.txt"
  echo "tee -q -o $out/sram_cells.txt dump t:\$__SRAM_*"
  echo "tee -q -o $out/unmapped_memories.txt select -list t:\$mem_v2 t:\$mem"
  echo "write_rtlil $out/memories_mapped.il"
} >"$out/memories.ys"
yosys_run memories
# Memories without a macro: only asynchronously read ones (an FPGA's distributed RAM, the match
# unit's scan copies) may become flip-flop arrays, counted in the logic's area and power.
if [ -s "$out/unmapped_memories.txt" ]; then
  "$PYTHON" asic/sram_shapes.py asynchronous "$out/unmapped_memories.txt" "$out/memories.json" ||
    fail "memories left unmapped (would become flip-flops): $(tr '\n' ' ' <"$out/unmapped_memories.txt")"
  echo "asic.sh: asynchronously read memories as flip-flop arrays: $(wc -l <"$out/unmapped_memories.txt")"
fi
(cd asic && "$PYTHON" sram_views.py "$out" "$lib")

# --- 2. standard cells, the top's units kept
ps=$(awk -v t="$clock_ns" 'BEGIN { printf "%d", t * 1000 }')
printf 'set_driving_cell %s\nset_load %s\n' "$drive" "$port_load" >"$out/abc.constr"
sed "s/@PS@/$ps/g; s|@CONSTR@|$out/abc.constr|g" asic/abc_map.script.in | grep -v '^#' >"$out/abc.script"
{
  echo "read_rtlil $out/memories_mapped.il"
  echo "read_verilog -lib $out/sram_box.v"
  echo "techmap -map $out/sram_map.v t:\$__SRAM_*"
  echo "hierarchy -top $TOP"
  # The units (the modules of the top's cells) stay; everything below them is flattened in.
  echo "select -set units $TOP/t:* %M"
  echo "setattr -mod -set keep_hierarchy 1 @units"
  echo "flatten"
  echo "synth -top $TOP -run fine: -noabc"
  echo "dfflibmap -liberty $yosys_lib"
  if [ "$mapper" = abc ]; then
    echo "abc -liberty $yosys_lib -script $out/abc.script"
  else
    echo "techmap -map $out/gate_cells.v"
    # Every simple gate must have become a library cell.
    echo "select -assert-none t:\$\_*"
  fi
  echo "setundef -zero"
  [ -z "$tie" ] || echo "hilomap -singleton $tie"
  echo "opt_clean -purge"
  echo "tee -q -o $out/stat.txt stat -liberty $out/cells.lib -top $TOP"
  echo "write_json $out/netlist_units.json"
  echo "setattr -mod -unset keep_hierarchy @units"
  echo "flatten"
  echo "opt_clean -purge"
  if [ "$mapper" = abc ]; then
    echo "write_verilog -noattr -noexpr $out/netlist.v"
  else
    # The cells' port directions for asic/fanout_buffers.py.
    echo "read_liberty -lib $out/cells.lib"
    echo "write_json $out/flat.json"
  fi
} >"$out/cells.ys"
if [ "$mapper" = direct ]; then
  asic_gate_rules "$lib" "$out" || fail "a gate has no cell in $lib: $out/gate_cells.log"
fi
TIMEFORMAT='%R'
{ time yosys_run cells; } 2>"$out/cells.time"
log "  Yosys done ($(cat "$out/cells.time") s for the mapping)"
if [ "$mapper" = direct ]; then
  "$PYTHON" asic/fanout_buffers.py "$out/flat.json" "$out/flat_buffered.json" --top "$TOP" \
    --buffer "$fanout_buffer" --fanout 12 --skip clk >"$out/buffers.json" || fail "fanout buffering failed"
  {
    # The JSON holds the cells' and macros' black boxes too (write_verilog leaves them out).
    echo "read_json $out/flat_buffered.json"
    echo "hierarchy -top $TOP"
    echo "write_verilog -noattr -noexpr $out/netlist.v"
  } >"$out/buffered.ys"
  yosys_run buffered
  log "  buffer trees: $(cat "$out/buffers.json")"
fi
buffers_arg=()
[ "$mapper" = abc ] || buffers_arg=(--buffers "$out/buffers.json")
"$PYTHON" asic/area_report.py "$out/netlist_units.json" --top "$TOP" --liberty "$out/cells.lib" \
  --nand2 "$nand2" --sram "$out/sram.json" ${buffers_arg[@]+"${buffers_arg[@]}"} >"$out/area.json" || fail "a unit of $TOP has no cells: miscompiled netlist ($out/area.json)" 3

# --- 3. timing
half=$(awk -v t="$clock_ns" 'BEGIN { printf "%.4f", 0.2 * t }')
{
  echo "# generated by scripts/asic.sh: ${clock_ns} ns clock; inputs and outputs take 20 % of it"
  echo "create_clock -name clk -period $clock_ns [get_ports clk]"
  echo "set_input_delay $half -clock clk [delete_from_list [all_inputs] [get_ports clk]]"
  echo "set_output_delay $half -clock clk [all_outputs]"
  echo "set_input_transition 0.1 [all_inputs]"
  echo "set_load 0.010 [all_outputs]"
  [ -z "$wireload" ] || echo "set_wire_load_model -name $wireload"
} >"$out/constraints.sdc"
export ASIC_LIBS="$out/cells.lib $out/sram.lib" ASIC_NETLIST="$out/netlist.v" ASIC_TOP="$TOP"
export ASIC_SDC="$out/constraints.sdc" ASIC_OUT="$out"
log "timing (OpenSTA)"
nice sta -no_splash -exit asic/sta_timing.tcl >"$out/sta_timing.log" 2>&1 || fail "sta failed: $out/sta_timing.log"
grep -q '^worst_slack ' "$out/sta_timing.log" || fail "sta gave no slack: $out/sta_timing.log"

# --- 4. power from a gate-level frame (scripts/asic.sh --no-power skips it)
if [ "$power" = 1 ]; then
  . asic/frame_power.sh
fi

# --- 5. the report
seconds=$(awk -v a="$t_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
(cd asic && "$PYTHON" asic_report.py "$out" --config "$label" --lib "$lib" --clock-ns "$clock_ns" \
  --mapper "$mapper" --seconds "$seconds" --text "$out/report.txt") >"$out/report.json"
if [ "$json" = 1 ]; then
  cat "$out/report.json"
else
  cat "$out/report.txt"
  echo "  (netlist, logs and report.json in $out)"
fi
