# Sourced by scripts/asic.sh and scripts/check-asic.sh: a library's Liberty files and its gate
# rules, written the same way for both.
#   asic_liberty LIB DIR      -> DIR/cells.lib (the library) and DIR/cells_yosys.lib (what Yosys
#                                maps to: sky130's with its dont_use cells marked, else a copy);
#                                prints why and returns 2 when the library is missing
#   asic_gate_rules LIB DIR   -> DIR/gate_cells.v from DIR/cells_yosys.lib (asic/gate_cells.py),
#                                its summary in DIR/gate_cells.log
# Needs PDK (the directory of the .lib.gz files), run from the repository's root.
ASIC_OSU018_LIB=/usr/share/qflow/tech/osu018/osu018_stdcells.lib

asic_liberty() {
  local lib=$1 dir=$2
  case "$lib" in
    sky130) [ -f "$PDK/sky130hd_tt.lib.gz" ] || { echo "no $PDK/sky130hd_tt.lib.gz (set NLOCSM_PDK_DIR)"; return 2; }
            zcat "$PDK/sky130hd_tt.lib.gz" >"$dir/cells.lib"
            /usr/bin/python3 asic/liberty_for_yosys.py "$dir/cells.lib" "$dir/cells_yosys.lib" \
              '__lpflow_' '__probe_' '__clkdlybuf' '__dlygate' '__dlymetal' 2>"$dir/liberty.log" ;;
    nangate45) [ -f "$PDK/nangate45_typ.lib.gz" ] || { echo "no $PDK/nangate45_typ.lib.gz (set NLOCSM_PDK_DIR)"; return 2; }
            zcat "$PDK/nangate45_typ.lib.gz" >"$dir/cells.lib"
            cp "$dir/cells.lib" "$dir/cells_yosys.lib" ;;
    osu018) [ -f "$ASIC_OSU018_LIB" ] || { echo "no $ASIC_OSU018_LIB (apt-get install qflow-tech-osu018)"; return 2; }
            cp "$ASIC_OSU018_LIB" "$dir/cells.lib"
            cp "$dir/cells.lib" "$dir/cells_yosys.lib" ;;
    *) echo "unknown library '$lib'; known: sky130 nangate45 osu018"; return 2 ;;
  esac
}

asic_gate_rules() {
  local lib=$1 dir=$2 exclude=()
  # sky130: no clock-tree cells and no _0 (weaker than _1) drives for logic.
  [ "$lib" != sky130 ] || exclude=('__clk' '_0$')
  /usr/bin/python3 asic/gate_cells.py "$dir/cells_yosys.lib" "$dir/gate_cells.v" \
    "${exclude[@]+"${exclude[@]}"}" 2>"$dir/gate_cells.log"
}
