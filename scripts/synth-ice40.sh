#!/usr/bin/env bash
# The accelerator on a Lattice iCE40 UP5K: Yosys synth_ice40, nextpnr-ice40 place and route
# (the only flow here that measures a clock after routing), icepack, icetime. Run with --help.
set -euo pipefail

# The default configuration: the best one found that fits the UP5K (5280 logic cells of a LUT4,
# a carry and a DFF; 30 EBR of 4 Kbit; 8 SB_MAC16; 4 SPRAM of 256 Kbit). Parameters not listed
# keep nlocsm_accel's defaults (the paper's: 15-bit sin/cos, values s2.8, INITIATION_INTERVAL 6).
#   MAP_BYTES 65536      a 64 KiB map window in the four SPRAMs (the paper's 10 m x 16 m test
#                        map at 5 cm is 200 x 320 = 64000 cells)
#   COORD_INT 9          cells up to +-512, enough for that window
#   COORD_FRAC 6         coordinates in 16 bits, so that each of the coordinate unit's and the
#                        matrix multiplier's products takes one SB_MAC16
#   JACOBIAN_INT 9       |j3| <= |grad M| |s_i| < sqrt(2) x 362 cells (18 m at 5 cm) < 512
#   JACOBIAN_FRAC 6      j in 16 bits: one SB_MAC16 per MAC product
#   ACCUMULATOR_INT 28   512 points x j3^2 < 2^27, plus a guard bit
DEFAULT_PARAMS="MAP_BYTES=65536 COORD_INT=9 COORD_FRAC=6 JACOBIAN_INT=9 JACOBIAN_FRAC=6 ACCUMULATOR_INT=28"
# Units whose multipliers stay in LUTs: with the widths above the others need exactly the
# UP5K's 8 SB_MAC16 (coordinate 2, matrix multiplier 1, MAC 3, map address 1, size check 1).
DEFAULT_SOFT_MUL="u_gradient"
DEVICE=up5k
PACKAGE=sg48
TOP=nlocsm_accel
HARNESS=nlocsm_ice40_harness
PYTHON=/usr/bin/python3

usage() {
  cat <<EOF
usage: scripts/synth-ice40.sh [--param NAME=VALUE ...] [--paper] [--soft-mul "UNIT ..."]
                              [--freq MHZ] [--seed N] [--json] [--out DIR]

Synthesises $TOP inside scripts/$HARNESS.sv (its ~150 AXI ports become two shift chains on
5 pins, each port registered on the far side as in the SoC) with
  synth_ice40 -dsp -spram     SB_MAC16 for multipliers, SB_SPRAM256KA for the map memory
                              (its read data is marked don't-care while a write shares the
                              address: the stream writes the map only while the datapath is
                              idle, see rtl/map_memory_single.sv)
then nextpnr-ice40 --$DEVICE --package $PACKAGE (pins unconstrained), icepack and icetime, and
prints LUT4 / DFF / SB_CARRY cells, logic cells, EBR, SPRAM, DSP and I/O use against the
device and the clock after place and route (nextpnr's Fmax; icetime's estimate beside it).
Neither nextpnr 0.4 nor icetime times a path through an unregistered SB_MAC16 (they take its
tied-off CLK as a clock and cut the path at the DSP), and the accelerator's multipliers are
unregistered: the report gives the two cut halves so that the DSP's own delay can be added.

Parameters: the defaults are "$DEFAULT_PARAMS";
  --param NAME=VALUE   overrides one (repeatable);
  --paper              starts from $TOP's own defaults instead (the paper configuration;
                       give it before any --param).
  --soft-mul "..."     units whose multipliers stay in LUTs (default "$DEFAULT_SOFT_MUL";
                       "" for none). Multipliers with a constant operand always do.
  --freq MHZ           nextpnr's target (default 24); --seed N (default 1).
  --abc                map LUTs with abc instead of abc9 (synth_ice40 -abc9 -device u, the
                       default, gives fewer logic cells and a faster clock here).
  --no-icetime         skip icetime (its UP5K chip database is built once with
                       icebox_chipdb -5 into out/cache when the system has none, ~30 s).
  --json               one JSON object on stdout instead of the summary.
  --out DIR            logs, netlist, asc, bin and reports (default out/synth-ice40).
Exit status: 0 fits and routes; 4 does not fit or does not route (the report says which
resource); 3 a unit of the accelerator was synthesised away (miscompiled netlist); 1 a tool
failed; 2 bad arguments.
EOF
}

cd "$(dirname "$0")/.."
read -ra params <<<"$DEFAULT_PARAMS"
soft_mul=$DEFAULT_SOFT_MUL
freq=24
seed=1
json=0
abc9="-abc9 -device u"
icetime=1
out=out/synth-ice40
while [ $# -gt 0 ]; do
  case "$1" in
    --param) params+=("${2:?--param needs NAME=VALUE}"); shift 2 ;;
    --param=*) params+=("${1#*=}"); shift ;;
    --paper) params=(); shift ;;
    --soft-mul) soft_mul="${2?--soft-mul needs a list}"; shift 2 ;;
    --freq) freq="${2:?}"; shift 2 ;;
    --seed) seed="${2:?}"; shift 2 ;;
    --json) json=1; shift ;;
    --abc) abc9=""; shift ;;
    --no-icetime) icetime=0; shift ;;
    --out) out="${2:?}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "synth-ice40.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

# shellcheck source=scripts/rtl_params.sh
. scripts/rtl_params.sh
rtl_params synth-ice40.sh "$TOP" "${params[@]+"${params[@]}"}"
for u in $soft_mul; do
  if ! grep -Eq "\) $u \(" "rtl/$TOP.sv"; then
    echo "synth-ice40.sh: $TOP has no instance $u" >&2
    exit 2
  fi
done
mkdir -p "$out"

{
  echo "# generated by scripts/synth-ice40.sh"
  sources=(rtl/*.sv)
  echo "read_verilog -sv ${sources[*]} scripts/$HARNESS.sv"
  [ -z "$chparam" ] || echo "chparam$chparam $TOP"
  [ -z "${value[AXIL_ADDR_W]+set}" ] || echo "chparam -set AXIL_ADDR_W ${value[AXIL_ADDR_W]} $HARNESS"
  echo "hierarchy -check -top $HARNESS"
  echo "synth_ice40 -top $HARNESS -dsp -spram $abc9 -run :coarse"
  # The map memory's single port reads and writes one address; SB_SPRAM256KA keeps its output
  # during a write where the RTL reads the old word. Nothing uses that word (writes happen only
  # while idle), so the read is marked don't-care during writes and the memory fits the SPRAM.
  echo "setattr -set no_rw_check 1 m:*u_map_read.g_shared.u_memory.mem"
  # Multipliers by a constant go to LUTs (shift-and-add; see scripts/synth.sh for the Yosys
  # 0.23 DSP-packing bug this also avoids), and so do those of the units in --soft-mul.
  echo "select -set mul_var_a t:\$mul %ci1:+[A] t:\$mul %d %co1:+[A] t:\$mul %i"
  echo "select -set mul_var_b t:\$mul %ci1:+[B] t:\$mul %d %co1:+[B] t:\$mul %i"
  echo "chtype -set \$__soft_mul t:\$mul @mul_var_a @mul_var_b %i %d"
  for u in $soft_mul; do
    # (the datapath's units sit in the generate block g_paper_datapath)
    echo "chtype -set \$__soft_mul t:\$mul */*\\u_accel.*$u.* %i"
  done
  echo "synth_ice40 -top $HARNESS -dsp -spram $abc9 -run coarse:"
  echo "tee -q -o $out/stat.txt stat"
  echo "write_json $out/netlist.json"
} >"$out/synth.ys"

# Which RTL the numbers belong to: rtl/ changes under active development.
rtl_state="$(cat rtl/*.sv | sha256sum | cut -c1-16) (rtl/*.sv sha256)"
if rev=$(git rev-parse --short HEAD 2>/dev/null); then
  changed=$(git status --porcelain -- rtl | wc -l)
  rtl_state+=", commit $rev"
  [ "$changed" = 0 ] || rtl_state+=" + $changed uncommitted rtl/ change(s)"
fi
TIMEFORMAT='%R %U %S'
status=0
{ time yosys -q -l "$out/yosys.log" -s "$out/synth.ys" >"$out/yosys.stdout" 2>&1; } 2>"$out/yosys.time" || status=$?
yosys_check synth-ice40.sh "$DEVICE" "$out/yosys.log" "$status"

# Place and route. A design that does not fit stops nextpnr right after packing.
rm -f "$out/pnr.json" "$out/nlocsm.asc" "$out/nlocsm.bin" "$out/icetime.txt"
if ! { time nextpnr-ice40 --"$DEVICE" --package "$PACKAGE" --json "$out/netlist.json" \
    --asc "$out/nlocsm.asc" --report "$out/pnr.json" --pcf-allow-unconstrained \
    --freq "$freq" --seed "$seed" --timing-allow-fail -l "$out/nextpnr.log" \
    >/dev/null 2>&1; } 2>"$out/nextpnr.time"; then
  status=4
fi
if [ -f "$out/nlocsm.asc" ]; then
  icepack "$out/nlocsm.asc" "$out/nlocsm.bin"
  if [ "$icetime" = 1 ]; then
    # Debian's fpga-icestorm ships icetime without the chip databases.
    chipdb=/usr/share/icebox/chipdb-5k.txt
    if [ ! -f "$chipdb" ]; then
      chipdb=out/cache/chipdb-5k.txt
      if [ ! -s "$chipdb" ]; then
        mkdir -p out/cache
        icebox_chipdb -5 >"$chipdb.tmp" && mv "$chipdb.tmp" "$chipdb"
      fi
    fi
    icetime -d "$DEVICE" -C "$chipdb" -P "$PACKAGE" -i -t -r "$out/icetime.txt" "$out/nlocsm.asc" \
      >"$out/icetime.log" 2>&1 || echo "synth-ice40.sh: icetime failed (see $out/icetime.log)" >&2
  fi
fi

"$PYTHON" scripts/synth_report.py ice40 --netlist "$out/netlist.json" --out "$out" \
  --yosys-version "$(yosys -V)" --rtl "$rtl_state" --nextpnr-version "$(nextpnr-ice40 --version 2>&1 | head -1)" \
  --device "$DEVICE" --package "$PACKAGE" --freq "$freq" --seed "$seed" \
  --soft-mul "$soft_mul" --abc9 "$abc9" "${overrides[@]+"${overrides[@]}"}" \
  >"$out/report.json"
"$PYTHON" scripts/synth_report.py ice40-text "$out/report.json" >"$out/report.txt"
if [ "$json" = 1 ]; then cat "$out/report.json"; else cat "$out/report.txt"; fi
read -r fits suspect < <("$PYTHON" -c 'import json, sys
r = json.load(open(sys.argv[1])); print(int(r["fits"]), len(r["sanity"]))' "$out/report.json")
[ "$fits" = 1 ] || status=4
if [ "$suspect" != 0 ]; then
  echo "synth-ice40.sh: suspect netlist, a unit was synthesised away (see $out/report.json)" >&2
  status=3
fi
exit "$status"
