# Sourced by scripts/asic.sh (step 4): the gate-level frame and OpenSTA's power from its toggles.
# Uses asic.sh's variables (out, lib, config, params, case_dir, scan, ROOT, PYTHON, TOP).

# The simulation netlist: the STA netlist with each cell replaced by its Liberty function
# (read_liberty without -lib; osu018's Verilog models use UDPs that Verilator rejects), the
# SRAM macros by their behavioural models (asic/sram_views.py), as written, not through Yosys.
{
  echo "read_verilog $out/netlist.v"
  echo "read_liberty -ignore_miss_func $out/cells.lib"
  # Tie cells have no Liberty function (read_liberty would leave sky130's conb_1 HI and LO
  # undriven, every constant 1 of the netlist an X): their functions given here.
  echo "delete sky130_fd_sc_hd__conb_1 LOGIC1_X1 LOGIC0_X1"
  echo "read_verilog $out/tie_cells.v"
  # The macros as black boxes here, their behavioural models appended to sim.v below: Yosys
  # 0.23's write_verilog drops the memory writes of a process it has not run proc on (the
  # models' byte-lane writes vanished, and with them every frame's equality with the model).
  echo "read_verilog -lib $out/sram_box.v"
  echo "hierarchy -top $TOP"
  # Not flattened: the cells stay modules (Verilator inlines them), so that the top holds the
  # netlist's nets only and they alone are made public (asic/harness: a control file), not the
  # cells' pins and internal wires (four times as many; with all of them public the generated
  # C++ was 109 MB).
  echo "opt_clean"
  echo "write_verilog -noattr $out/sim.v"
} >"$out/sim_netlist.ys"
cat >"$out/tie_cells.v" <<'V'
module sky130_fd_sc_hd__conb_1 (output HI, output LO); assign HI = 1'b1; assign LO = 1'b0; endmodule
module LOGIC1_X1 (output Z); assign Z = 1'b1; endmodule
module LOGIC0_X1 (output Z); assign Z = 1'b0; endmodule
V
yosys_run sim_netlist
cat "$out/sram_sim.v" >>"$out/sim.v"

# The harness: cmake into the out directory (Release), the project's accelerator libraries built
# there too. CONFIG_PARAMS: the configuration's overrides, for rtl_configurations().
overrides=$(IFS=,; echo "${params[*]+"${params[*]}"}")
log "gate-level frame: building the harness (Verilator, the netlist and the project's libraries)"
nice cmake -S asic/harness -B "$out/harness" -DNETLIST="$out/sim.v" -DCONFIG_NAME="$label" \
  -DCONFIG_PARAMS="$overrides" >"$out/harness_cmake.log" 2>&1 || fail "cmake failed: $out/harness_cmake.log"
nice cmake --build "$out/harness" --target asic_frame -j 2 >"$out/harness_build.log" 2>&1 || fail "harness build failed: $out/harness_build.log"
# The frames: the paper profile's (frame.json, power.json); with the match unit also the
# full-grid profile's (frame-full-grid.json, power-full-grid.json), since its goals are stated
# for both profiles.
profiles=(paper)
for p in "${params[@]+"${params[@]}"}"; do
  [ "$p" != MATCH_UNIT=1 ] || profiles+=(full-grid)
done
for profile in "${profiles[@]}"; do
  suffix=$([ "$profile" = paper ] || echo "-$profile")
  log "gate-level frame: $case_dir line $scan, profile $profile"
  status=0
  nice "$out/harness/asic_frame" "$case_dir" "$scan" "$label" "$out/toggles$suffix.txt" "$profile" \
    >"$out/frame$suffix.json" 2>"$out/frame$suffix.log" || status=$?
  [ "$status" = 0 ] || [ "$status" = 4 ] || fail "the gate-level frame failed: $out/frame$suffix.log"
  [ "$status" = 0 ] || fail "the gate-level frame differs from the model ($out/frame$suffix.json)" 4

  log "power (OpenSTA, activity of the $profile frame)"
  export ASIC_TOGGLES="$out/toggles$suffix.txt" ASIC_POWER_REPORT="$out/power_report$suffix.txt"
  nice sta -no_splash -exit asic/sta_power.tcl >"$out/sta_power$suffix.log" 2>&1 \
    || fail "sta power failed: $out/sta_power$suffix.log"
  "$PYTHON" - "$out" "$suffix" <<'PY' || fail "no power figures in $out/sta_power$suffix.log"
import json, re, sys
d, suffix = sys.argv[1], sys.argv[2]
log = open(d + "/sta_power" + suffix + ".log").read()
m = re.search(r"^power_total internal (\S+) switching (\S+) leakage (\S+) total (\S+)", log, re.M)
a = re.search(r"^activity nets (\d+) matched (\d+) pins (\d+) clocks (\d+)", log, re.M)
instances = {i["macro"]: i for i in json.load(open(d + "/sram.json"))["instances"]}
# The counter's scope below the top is the macro instance's name ("u_points.mem.0.0"); its type
# is in sim.v. Verilator shortens long names to a prefix and a hash ("...__Vhsh<hash>"): those
# take the instances no other scope named, which must all be of one type.
placed = dict((m.group(2), m.group(1)) for m in re.finditer(r"^\s*(sram_\S+)\s+\\?(\S+)\s*\(",
                                                           open(d + "/sim.v").read(), re.M))
counts = [line.split() for line in open(d + "/toggles" + suffix + ".txt") if line.startswith("memory ")]
unnamed = set(placed) - {f[1] for f in counts}
unnamed_types = {placed[n] for n in unnamed}
mems = []
for f in counts:
    kind = placed.get(f[1])
    if kind is None:
        if len(unnamed_types) != 1:
            sys.exit(f"memory scope {f[1]}: no instance of that name, and the unnamed ones are of types {unnamed_types}")
        kind = next(iter(unnamed_types))
    macro = instances[kind]
    mems.append({"scope": f[1], "reads": int(f[2]), "writes": int(f[3]), "macro": kind,
                 "read_pj": macro["read_pj"], "write_pj": macro["write_pj"]})
if len(mems) != len(placed):
    sys.exit(f"{len(mems)} memory counters for {len(placed)} macro instances")
json.dump({"internal_w": float(m.group(1)), "switching_w": float(m.group(2)),
           "leakage_w": float(m.group(3)), "total_w": float(m.group(4)),
           "activity_source": "toggle counts per net bit of the Verilated netlist over the frame",
           "nets_counted": int(a.group(1)), "nets_matched": int(a.group(2)),
           "pins_set": int(a.group(3)), "memories": mems}, open(d + "/power" + suffix + ".json", "w"), indent=1)
PY
done
