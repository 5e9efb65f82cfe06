#!/usr/bin/env bash
# CI's ASIC step: scripts/asic.sh on one small configuration (the paper's datapath with a 16 KiB
# map window and 128 scan points, sky130). Fails on a tool error, a unit synthesised away, a
# gate-level frame that differs from the model (asic.sh's own exit codes) and on any figure
# missing from its JSON; first proves asic/gate_cells.py's mapping rules for each library
# (asic/gate_cells_check.v). Prints two lines.
#   scripts/check-asic.sh [--out DIR] [--frame]
# Without --frame the gate-level frame is left out (--no-power): compiling the Verilated netlist
# (about 40,000 cells; 38 MB of generated C++) takes 6 to 22 minutes on two shared cores, more
# than CI's 5 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/asic/check
frame=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --frame) frame=1; shift ;;
    *) echo "check-asic.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
# asic/gate_cells.py's rules, for each library, proven equivalent (Yosys equiv_simple) on a module
# with every gate they map: the cells as their Liberty functions against Yosys's gates.
PDK=${NLOCSM_PDK_DIR:-../shared/pdk}
# shellcheck source=asic/liberty.sh
. asic/liberty.sh
rules=$(mktemp -d)
trap 'rm -rf "$rules"' EXIT
for lib in sky130 nangate45 osu018; do
  mkdir -p "$rules/$lib"
  why=$(asic_liberty "$lib" "$rules/$lib") || { echo "check-asic: $why" >&2; exit 1; }
  asic_gate_rules "$lib" "$rules/$lib" || { echo "check-asic: $(cat "$rules/$lib/gate_cells.log")" >&2; exit 1; }
  cat >"$rules/$lib.ys" <<YS
read_verilog -icells asic/gate_cells_check.v
synth -top gate_cells_check -noabc
design -save gold
techmap -map $rules/$lib/gate_cells.v
select -assert-none t:\$_*
read_liberty -ignore_miss_func $rules/$lib/cells_yosys.lib
flatten
design -stash gate
design -copy-from gold -as gold gate_cells_check
design -copy-from gate -as gate gate_cells_check
equiv_make gold gate equiv
hierarchy -top equiv
equiv_simple
equiv_status -assert
YS
  if ! yosys -q -l "$rules/$lib.log" -s "$rules/$lib.ys" >/dev/null 2>&1; then
    echo "check-asic: FAILED: asic/gate_cells.py's rules for $lib are not equivalent to Yosys's gates:" >&2
    grep -E 'ERROR|unproven' "$rules/$lib.log" | tail -5 >&2
    exit 1
  fi
done
echo "check-asic: gate_cells.py's rules proven equivalent for sky130, nangate45, osu018"

power=(--no-power)
[ "$frame" = 0 ] || power=()
mkdir -p "$(dirname "$out")"
start=$(date +%s)
scripts/asic.sh --config paper --param MAP_BYTES=16384 --param SCAN_POINTS=128 --lib sky130 \
  --clock-ns 10 "${power[@]+"${power[@]}"}" --json --out "$out" >"$out.json"
/usr/bin/python3 - "$out.json" "$(($(date +%s) - start))" "$frame" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1]))
frame = sys.argv[3] == "1"
need = ["worst_slack_ns", "fmax_mhz", "area.logic_um2", "area.logic_nand2_eq", "area.memory_um2",
        "at_65nm.fmax_mhz", "at_65nm.total_nand2_eq"]
need_frame = ["power.internal_w", "power.switching_w", "power.leakage_w", "energy.frame_j",
        "energy.frame_clocks_simulated", "frame.cycles_register",
        "at_65nm.power_at_paper_frame_rate_w"]
if frame:
    need += need_frame
missing = []
for k in need:
    v = r
    for part in k.split("."):
        v = v.get(part) if isinstance(v, dict) else None
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or (v <= 0 and k != "worst_slack_ns"):
        missing.append(k)
units = [u for u, x in r["area"]["units"].items() if x["cells"] == 0 and not x["macros"]]
bad_frame = frame and (not r["frame"]["equal_to_model"] or
                       r["power"]["nets_matched"] < 0.5 * r["power"]["nets_counted"])
if missing or units or bad_frame:
    print(f"check-asic: FAILED: missing {missing}, empty units {units}, frame {r.get('frame')}")
    sys.exit(1)
extra = ""
if frame:
    extra = (f", {r['energy']['power_at_clock_w'] * 1e3:.2f} mW at 100 MHz, frame equal to the model "
             f"({r['frame']['simulated_clocks']} clocks)")
print(f"check-asic: {r['config']} on sky130 ({r['mapper']} mapping): {r['area']['logic_nand2_eq']} NAND2 eq, "
      f"{r['fmax_mhz']} MHz{extra}, {sys.argv[2]} s")
PY
