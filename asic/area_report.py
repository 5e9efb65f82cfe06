#!/usr/bin/python3
"""Area per unit of the top from Yosys's JSON netlist (units kept as modules, asic.sh step 2).

  area_report.py NETLIST.json --top TOP --liberty CELLS.lib --nand2 CELL --sram SRAM.json
                 [--buffers BUFFERS.json]

Prints one JSON object: per unit (the top's instances) its standard-cell count, um^2 and NAND2
equivalents (um^2 / the NAND2's area), its SRAM macros; the top's own glue; the buffer trees
asic/fanout_buffers.py added to the flat netlist (counted with the logic); the totals. Exits 3
when a unit has no cell at all (a miscompiled netlist, not a small design).
"""
import argparse
import json
import re
import sys


def liberty_areas(path):
    areas, cell = {}, None
    pat_cell = re.compile(r'^\s*cell\s*\(\s*"?([A-Za-z0-9_]+)"?\s*\)')
    pat_area = re.compile(r'^\s*area\s*:\s*([0-9.eE+-]+)')
    for line in open(path):
        m = pat_cell.match(line)
        if m:
            cell = m.group(1)
            continue
        m = pat_area.match(line)
        if m and cell and cell not in areas:
            areas[cell] = float(m.group(1))
    return areas


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("netlist")
    ap.add_argument("--top", required=True)
    ap.add_argument("--liberty", required=True)
    ap.add_argument("--nand2", required=True)
    ap.add_argument("--sram", required=True)
    ap.add_argument("--buffers", help="asic/fanout_buffers.py's summary")
    a = ap.parse_args()
    areas = liberty_areas(a.liberty)
    nand2 = areas[a.nand2]
    modules = json.load(open(a.netlist))["modules"]
    srams = {(i["module"], i["cell"]): i for i in json.load(open(a.sram))["instances"]}
    macro_area = {i["macro"]: i["area_um2"] for i in srams.values()}

    def tally(mod):
        cells, area, macros, unknown = 0, 0.0, [], set()
        for c in modules[mod]["cells"].values():
            t = c["type"]
            if t in macro_area:
                macros.append({"macro": t, "area_um2": macro_area[t]})
            elif t in areas:
                cells += 1
                area += areas[t]
            else:
                unknown.add(t)
        return cells, area, macros, unknown

    units, problems = {}, []
    top_cells = modules[a.top]["cells"]
    glue = {"cells": 0, "area_um2": 0.0}
    for name, c in sorted(top_cells.items()):
        t = c["type"]
        if t in modules and t not in macro_area:
            cells, area, macros, unknown = tally(t)
            if unknown:
                problems.append(f"{name}: cells of no library: {sorted(unknown)}")
            if cells == 0 and not macros:
                problems.append(f"{name}: no cells")
            units[name] = {"module": t, "cells": cells, "area_um2": round(area, 2),
                           "nand2_eq": round(area / nand2), "macros": macros}
        elif t in areas:
            glue["cells"] += 1
            glue["area_um2"] += areas[t]
    glue["nand2_eq"] = round(glue["area_um2"] / nand2)
    buffers = {"cells": 0, "area_um2": 0.0}
    if a.buffers:
        b = json.load(open(a.buffers))
        buffers = {"cell": b["buffer"], "cells": b["buffers"], "nets": b["nets_buffered"],
                   "area_um2": round(b["buffers"] * areas[b["buffer"]], 2)}
    buffers["nand2_eq"] = round(buffers["area_um2"] / nand2)
    logic = sum(u["area_um2"] for u in units.values()) + glue["area_um2"] + buffers["area_um2"]
    memory = sum(m["area_um2"] for u in units.values() for m in u["macros"])
    report = {"nand2_cell": a.nand2, "nand2_um2": nand2, "units": units, "top_glue": glue,
              "fanout_buffers": buffers,
              "logic_cells": sum(u["cells"] for u in units.values()) + glue["cells"] + buffers["cells"],
              "logic_um2": round(logic, 1), "logic_nand2_eq": round(logic / nand2),
              "memory_um2": round(memory, 1), "memory_nand2_eq": round(memory / nand2),
              "total_um2": round(logic + memory, 1),
              "total_nand2_eq": round((logic + memory) / nand2), "problems": problems}
    print(json.dumps(report, indent=1))
    if problems:
        print("area_report: " + "; ".join(problems), file=sys.stderr)
        sys.exit(3)


if __name__ == "__main__":
    main()
