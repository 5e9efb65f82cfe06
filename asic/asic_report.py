#!/usr/bin/python3
"""The run's figures in one JSON object on stdout, and the summary text (scripts/asic.sh step 5).

  asic_report.py OUTDIR --config C --lib L --clock-ns T --seconds S [--text FILE]

Reads OUTDIR/area.json, sram.json, sta_timing.log, critical_path.txt, netlist.v and, when
present, power.json (asic/frame_power.sh) and frame.json (the gate-level frame), and
frame-PROFILE.json with power-PROFILE.json for the frames of other profiles. --text FILE
also writes the summary to FILE, from the same figures (the JSON's are rounded). 65 nm figures: asic/node_scaling.py; NAND2 at
65 nm = the paper's Table 4 area / gates (1.49 x 1.23 mm^2 / 1.37 M = 1.34 um^2).
"""
import argparse
import glob
import json
import os
import re
import subprocess

import node_scaling
import sram_model

# The paper's frame rate: 8.98 ms a frame at 100 MHz (its Table 3 / section 5), 111.29 frames/s.
PAPER_FPS = 1e3 / 8.98
TABLE4 = {"gates": 1.37e6, "memory_kb": 259, "fmax_mhz": 116, "power_mw": 11.2,
          "frame_ms": 5.94, "area_mm2": 1.49 * 1.23, "vdd": 1.08}
NAND2_65_UM2 = TABLE4["area_mm2"] * 1e6 / TABLE4["gates"]


def tool_versions():
    def first(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True).stdout.strip().splitlines()[0]
        except (OSError, IndexError):
            return None
    return {"yosys": first(["yosys", "-V"]), "sta": first(["sta", "-version"]),
            "verilator": first(["verilator", "--version"])}


def critical_path(path):
    cells, start, end = [], None, None
    for line in open(path):
        m = re.match(r"^Startpoint: (\S+)", line)
        if m:
            start = m.group(1)
        m = re.match(r"^Endpoint: (\S+)", line)
        if m:
            end = m.group(1)
        m = re.match(r"^\s+(?:[0-9.]+\s+){2}([0-9.]+)\s+([0-9.]+) ([v^]) (\S+) \((\S+)\)", line)
        if m and "/" in m.group(4):
            cells.append({"pin": m.group(4), "cell": m.group(5), "delay_ns": float(m.group(1)),
                          "arrival_ns": float(m.group(2)), "edge": "rise" if m.group(3) == "^" else "fall"})
        if "data arrival time" in line:
            break
    return {"startpoint": start, "endpoint": end, "cells": cells}


def frame_energy(frame, power, sram, f_hz, fmax, f65, fmax65_mhz):
    """A frame's energy from its simulated clocks and power, its 65 nm energy at the scaled fmax,
    and the 65 nm dynamic energy and static power it is made of."""
    clocks = frame["simulated_clocks"]
    mem_dyn_j = sum(m["reads"] * m["read_pj"] + m["writes"] * m["write_pj"] for m in power["memories"]) * 1e-12
    mem_leak_w = sum(i["count"] * i["leakage_uw"] for i in sram["instances"]) * 1e-6
    logic_dyn_w = power["internal_w"] + power["switching_w"]
    e_frame = (logic_dyn_w + power["leakage_w"]) * clocks / f_hz + mem_dyn_j + mem_leak_w * clocks / f_hz
    energy = {"frame_clocks_simulated": clocks, "frame_clocks_ledger": frame["ledger_clocks"],
              "logic_dynamic_j": logic_dyn_w * clocks / f_hz, "memory_dynamic_j": mem_dyn_j,
              "leakage_j": (power["leakage_w"] + mem_leak_w) * clocks / f_hz,
              "internal_w": power["internal_w"], "switching_w": power["switching_w"],
              "logic_leakage_w": power["leakage_w"],
              "memory_dynamic_w": mem_dyn_j * f_hz / clocks, "memory_leakage_w": mem_leak_w,
              "frame_j": e_frame, "power_at_clock_w": e_frame * f_hz / clocks,
              "frame_ms_at_fmax": frame["ledger_clocks"] / (fmax * 1e3),
              "fps_at_fmax": fmax * 1e6 / frame["ledger_clocks"]}
    dyn65 = (logic_dyn_w * clocks / f_hz + mem_dyn_j) * f65["energy"]
    leak65 = (power["leakage_w"] + mem_leak_w) * f65["static_power"]
    energy["energy_frame_j_65nm"] = dyn65 + leak65 * clocks / (fmax65_mhz * 1e6)
    return energy, dyn65, leak65


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("outdir")
    ap.add_argument("--config", required=True)
    ap.add_argument("--lib", required=True)
    ap.add_argument("--clock-ns", type=float, required=True)
    ap.add_argument("--mapper", required=True, help="direct or abc (scripts/asic.sh --mapper)")
    ap.add_argument("--seconds", type=float, required=True)
    ap.add_argument("--text", metavar="FILE", help="also write the summary text to FILE")
    a = ap.parse_args()
    d = a.outdir
    area = json.load(open(os.path.join(d, "area.json")))
    sram = json.load(open(os.path.join(d, "sram.json")))
    slack = float(re.search(r"^worst_slack (\S+)", open(os.path.join(d, "sta_timing.log")).read(), re.M).group(1))
    logic_fmax = 1e3 / (a.clock_ns - slack)
    macro_min = max(i["min_period_ns"] for i in sram["instances"])
    fmax = min(logic_fmax, 1e3 / macro_min)
    # sram.json lists each memory module once; a module instantiated twice (the pipelined
    # configuration's two map banks) is two macros: count the macro's instances in the netlist.
    netlist = open(os.path.join(d, "netlist.v")).read()
    for i in sram["instances"]:
        i["count"] = max(1, len(re.findall(r"^\s*" + re.escape(i["macro"]) + r"\s", netlist, re.M)))
    node, vdd = sram_model.LIB_NODE[a.lib]
    f65 = node_scaling.factors(node, vdd)
    r = {"config": a.config, "lib": a.lib, "mapper": a.mapper, "clock_ns": a.clock_ns, "node_nm": int(node), "vdd": vdd,
         "worst_slack_ns": round(slack, 4), "fmax_logic_mhz": round(logic_fmax, 2),
         "sram_min_period_ns": round(macro_min, 3), "fmax_mhz": round(fmax, 2),
         "fmax_limited_by": "logic" if logic_fmax <= 1e3 / macro_min else "sram minimum period",
         "critical_path": critical_path(os.path.join(d, "critical_path.txt")),
         "area": area, "sram": sram["instances"], "sram_model": sram["source"].splitlines()[0]}
    logic65 = area["logic_um2"] * f65["area"]
    # Memory at 65 nm: the sky130 macros scaled from 130 nm (the model's own source).
    mem_f = node_scaling.factors("130", sram_model.SKY130_VDD)
    mem65 = sum(i["count"] * i["tiles"] * sram_model.TILES["1rw" if i["kind"] == "1rw" else "2port"]["area_um2"]
                for i in sram["instances"]) * mem_f["area"]
    n65 = {"scaling": f65, "source": "Stillmaker and Baas 2017, asic/node_scaling.py",
           "nand2_um2": round(NAND2_65_UM2, 3),
           "logic_nand2_eq_lib": area["logic_nand2_eq"],
           "logic_um2": round(logic65), "logic_nand2_eq": round(logic65 / NAND2_65_UM2),
           "memory_um2": round(mem65), "memory_nand2_eq": round(mem65 / NAND2_65_UM2),
           "fmax_mhz": round(fmax / f65["delay"], 1)}
    n65["total_nand2_eq"] = n65["logic_nand2_eq"] + n65["memory_nand2_eq"]
    frame_path = os.path.join(d, "frame.json")
    power_path = os.path.join(d, "power.json")
    f_hz = 1e9 / a.clock_ns
    if os.path.exists(frame_path) and os.path.exists(power_path):
        frame, power = json.load(open(frame_path)), json.load(open(power_path))
        r["frame"], r["power"] = frame, power
        r["energy"], dyn65, leak65 = frame_energy(frame, power, sram, f_hz, fmax, f65, n65["fmax_mhz"])
        clocks = frame["simulated_clocks"]
        fps_paper = PAPER_FPS
        n65["energy_frame_j"] = r["energy"]["energy_frame_j_65nm"]
        n65["power_at_paper_frame_rate_w"] = dyn65 * fps_paper + leak65
        n65["power_at_fmax_continuous_w"] = dyn65 * n65["fmax_mhz"] * 1e6 / clocks + leak65
        n65["paper_fps"] = round(PAPER_FPS, 2)
        n65["fps_at_fmax"] = n65["fmax_mhz"] * 1e6 / frame["ledger_clocks"]
    # Frames of other profiles (asic/frame_power.sh: the match unit's full-grid frame).
    for path in sorted(glob.glob(os.path.join(d, "frame-*.json"))):
        profile = os.path.basename(path)[len("frame-"):-len(".json")]
        extra_power = os.path.join(d, f"power-{profile}.json")
        if not os.path.exists(extra_power):
            continue
        frame, power = json.load(open(path)), json.load(open(extra_power))
        energy, _, _ = frame_energy(frame, power, sram, f_hz, fmax, f65, n65["fmax_mhz"])
        r.setdefault("frames", {})[profile] = {"frame": frame, "power": power, "energy": energy}
    n65["goals"] = {"fmax_ge_116_mhz": n65["fmax_mhz"] >= TABLE4["fmax_mhz"],
                    "nand2_eq_le_1_37m": n65["total_nand2_eq"] <= TABLE4["gates"]}
    if "power_at_paper_frame_rate_w" in n65:
        n65["goals"]["power_le_11_2_mw"] = n65["power_at_paper_frame_rate_w"] <= 11.2e-3
    r["at_65nm"] = n65
    r["table4"] = TABLE4
    r["tool_versions"] = tool_versions()
    r["seconds"] = round(a.seconds, 1)
    print(json.dumps(r, indent=1))
    if not a.text:
        return
    text = []
    text.append(f"asic: {a.config} on {a.lib} ({node} nm, {vdd} V), clock {a.clock_ns} ns, "
                f"{a.mapper} mapping")
    text.append(f"  area: logic {area['logic_um2']:.0f} um^2 = {area['logic_nand2_eq']} NAND2 eq "
                 f"({area['logic_cells']} cells); memory {area['memory_um2'] / 1e6:.2f} mm^2 = "
                 f"{area['memory_nand2_eq']} NAND2 eq ({len(sram['instances'])} macros)")
    for k, u in area["units"].items():
        mac = " + " + ", ".join(m["macro"] for m in u["macros"]) if u["macros"] else ""
        text.append(f"    {k:14s} {u['cells']:6d} cells {u['area_um2']:10.0f} um^2 {u['nand2_eq']:7d} NAND2{mac}")
    fb = area.get("fanout_buffers", {})
    if fb.get("cells"):
        text.append(f"    {'buffer trees':14s} {fb['cells']:6d} cells {fb['area_um2']:10.0f} um^2 "
                    f"{fb['nand2_eq']:7d} NAND2 ({fb['cell']} on {fb['nets']} nets)")
    text.append(f"  timing: worst slack {slack:.3f} ns, logic fmax {logic_fmax:.1f} MHz, "
                 f"fmax {fmax:.1f} MHz ({r['fmax_limited_by']})")
    cp = r["critical_path"]
    text.append(f"  critical path ({len(cp['cells'])} pins): " +
                 " ".join(c["cell"].split("__")[-1] for c in cp["cells"][1::2]))
    frames = ([("paper", r["energy"])] if "energy" in r else []) + \
        [(k, v["energy"]) for k, v in r.get("frames", {}).items()]
    for profile, e in frames:
        label = "frame" if profile == "paper" and len(frames) == 1 else f"frame ({profile})"
        text.append(f"  {label}: {e['frame_clocks_simulated']} clocks simulated (ledger {e['frame_clocks_ledger']}), "
                     f"{e['frame_j'] * 1e6:.3f} uJ, {e['power_at_clock_w'] * 1e3:.2f} mW at the clock; "
                     f"{e['fps_at_fmax']:.0f} fps at fmax")
        text.append(f"         at the clock: internal {e['internal_w'] * 1e3:.3f} mW, switching "
                     f"{e['switching_w'] * 1e3:.3f} mW, logic leakage {e['logic_leakage_w'] * 1e3:.4f} mW, "
                     f"memory dynamic {e['memory_dynamic_w'] * 1e3:.3f} mW, memory leakage "
                     f"{e['memory_leakage_w'] * 1e3:.4f} mW")
    text.append(f"  65 nm: {n65['fmax_mhz']} MHz, logic {n65['logic_nand2_eq']} + memory "
                 f"{n65['memory_nand2_eq']} = {n65['total_nand2_eq']} NAND2 eq; goals {n65['goals']}")
    if "power_at_paper_frame_rate_w" in n65:
        text.append(f"         {n65['power_at_paper_frame_rate_w'] * 1e3:.2f} mW at the paper's frame rate, "
                     f"{n65['power_at_fmax_continuous_w'] * 1e3:.2f} mW at fmax continuously")
    with open(a.text, "w") as f:
        f.write("".join(line + "\n" for line in text))


if __name__ == "__main__":
    main()
