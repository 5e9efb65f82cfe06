#!/usr/bin/python3
"""Reports for scripts/synth.sh and scripts/synth-ice40.sh; standard library only.

  synth_report.py analyse NETLIST.json [--log yosys.log] [--config NAME] ... > report.json
  synth_report.py text report.json
      resources and logic depth of a netlist mapped by synth_xilinx (xc7), described below;
  synth_report.py ice40 --netlist NETLIST.json --out DIR ... > report.json
  synth_report.py ice40-text report.json
      iCE40 cell counts from the netlist, utilisation and Fmax from nextpnr's report and log,
      icetime's estimate.

Resources. LUTs are LUT1..LUT6 plus INV (Yosys keeps inverters as cells; Vivado folds them
into the neighbouring LUT) plus SRL16E/SRLC32E plus LUT RAM (one LUT per 64 bits of storage, as
Vivado's "LUT as memory"). Flip-flops are FDRE/FDSE/FDCE/FDPE. Block RAM in KB counts a RAMB36E1
as 4.5 KB (36 Kbit) and a RAMB18E1 as 2.25 KB. The per-unit numbers follow the hierarchy: each
leaf cell belongs to the top-level instance above it (fx_* helpers to the unit instantiating
them); cells directly in the top are "(top)".

Logic depth (a clock proxy: Yosys has no 7-series timing). The netlist is flattened here and
each net bit gets the deepest combinational path that reaches it from a sequential element:
  - start and end points: FD* flip-flops, RAMB* ports (their reads are synchronous), registered
    DSP48E1 ports, SRL inputs and outputs, the LUT RAM write side;
  - LUT1..6 count one level each; INV counts none (Vivado absorbs it);
  - CARRY4, MUXF7/MUXF8 and unregistered DSP48E1 stages are traversed, counted on the side
    (carry4, muxf, dsp), not as LUT levels; a CARRY4 output bit depends only on the lower bits;
  - a LUT RAM or variable SRL read (address to data) counts one LUT level.
logic_levels is the largest LUT count over register-to-register paths (ties: more CARRY4).
logic_levels_all_cells is Vivado's "Logic Levels" convention instead: every LUT, CARRY4, MUXF
and combinational DSP stage counts one. deepest_carry_path and deepest_dsp_path are the
register-to-register paths with the most CARRY4 cells and the most unregistered DSP48E1 stages
(then the most LUTs); an unregistered multiply in a DSP48E1 takes several nanoseconds, more than
a few LUT levels, so read the three together. Paths from top-level inputs or to top-level outputs
(the AXI ports, registered outside the accelerator) are reported separately under io_paths.
"""

import argparse
import json
import re
import sys
import time
from collections import Counter, defaultdict

LUT_TYPES = {"LUT1", "LUT2", "LUT3", "LUT4", "LUT5", "LUT6"}
FF_TYPES = {"FDRE", "FDSE", "FDCE", "FDPE"}
LATCH_TYPES = {"LDCE", "LDPE"}
SRL_TYPES = {"SRL16E", "SRLC16E", "SRLC32E"}
# LUT RAM primitives and the LUTs each occupies.
LUTRAM_LUTS = {
    "RAM16X1S": 1, "RAM32X1S": 1, "RAM64X1S": 1, "RAM128X1S": 2, "RAM256X1S": 4,
    "RAM16X1D": 2, "RAM32X1D": 2, "RAM64X1D": 2, "RAM128X1D": 4, "RAM256X1D": 8,
    "RAM32M": 4, "RAM64M": 4, "RAM32M16": 8, "RAM64M8": 8,
}
BRAM_KB = {"RAMB36E1": 4.5, "RAMB18E1": 2.25}
MUXF_TYPES = {"MUXF7", "MUXF8"}
IGNORED_TYPES = {"BUFG", "GND", "VCC", "IBUF", "OBUF"}

# Xilinx XC7Z020 programmable logic, for utilisation percentages.
XC7Z020 = {"lut": 53200, "ff": 106400, "dsp": 220, "ramb36": 140}

# Counter slots of a path: LUT levels, CARRY4 cells, MUXF cells, combinational DSP stages,
# all cells (Vivado convention).
LUT, CARRY, MUXF, DSP, ALL = range(5)
ZERO = (0, 0, 0, 0, 0)


def dsp_registers_used(params):
    """The register stages a DSP48E1 uses, of AREG, BREG, MREG, PREG (in that order): those whose
    parameter is non-zero (AREG/BREG: at least one stage), MREG only with the multiplier in use
    (USE_MULT not NONE)."""
    mult = str(params.get("USE_MULT", "MULTIPLY")).strip('"') != "NONE"
    return [a for a in ("AREG", "BREG", "MREG", "PREG")
            if param_int(params, a, 1) and (a != "MREG" or mult)]


def param_int(params, name, default):
    v = params.get(name)
    if v is None:
        return default
    if isinstance(v, int):
        return v
    s = str(v).strip()
    if s and set(s) <= {"0", "1"}:
        return int(s, 2)
    try:
        return int(s)
    except ValueError:
        return default


def unit_of(path):
    return path[0] if len(path) > 1 else "(top)"


class Flat:
    """The leaf cells of the design with global net bit numbers."""

    def __init__(self, modules, top):
        self.modules = modules
        self.cells = []  # (path tuple, type, parameters, connections{port: [bits]}, dirs)
        self.next_bit = 1 << 40  # fresh ids above Yosys's own
        topm = modules[top]
        self.top_inputs = set()
        self.top_outputs = set()
        for p in topm["ports"].values():
            for b in p["bits"]:
                if isinstance(b, int):
                    (self.top_inputs if p["direction"] == "input" else self.top_outputs).add(b)
        self._walk(top, (), None)

    def _walk(self, mname, path, portmap):
        m = self.modules[mname]
        local = {}
        if portmap is None:
            def g(b):
                return b
        else:
            local.update(portmap)

            def g(b):
                if not isinstance(b, int):
                    return b
                if b not in local:
                    local[b] = self.next_bit
                    self.next_bit += 1
                return local[b]
        for cname, c in m["cells"].items():
            t = c["type"]
            conns = {p: [g(b) for b in bits] for p, bits in c["connections"].items()}
            sub = self.modules.get(t)
            if sub is not None and not sub.get("attributes", {}).get("blackbox"):
                pm = {}
                for pname, port in sub["ports"].items():
                    outer = conns.get(pname, [])
                    for i, b in enumerate(port["bits"]):
                        if isinstance(b, int):
                            pm[b] = outer[i] if i < len(outer) else "x"
                self._walk(t, path + (cname,), pm)
            else:
                self.cells.append((path + (cname,), t, c.get("parameters", {}), conns,
                                   c.get("port_directions", {})))


def resources(flat):
    total = Counter()
    per_unit = defaultdict(Counter)
    types = Counter()
    other = Counter()
    for path, t, params, conns, dirs in flat.cells:
        types[t] += 1
        u = per_unit[unit_of(path)]
        for c in (total, u):
            if t in LUT_TYPES:
                c["lut"] += 1
                c["lut_logic"] += 1
            elif t == "INV":
                c["lut"] += 1
                c["inv"] += 1
            elif t in SRL_TYPES:
                c["lut"] += 1
                c["srl"] += 1
            elif t in LUTRAM_LUTS:
                c["lut"] += LUTRAM_LUTS[t]
                c["lutram"] += LUTRAM_LUTS[t]
            elif t in FF_TYPES:
                c["ff"] += 1
            elif t in LATCH_TYPES:
                c["latch"] += 1
            elif t == "DSP48E1":
                c["dsp"] += 1
            elif t == "RAMB36E1":
                c["ramb36"] += 1
            elif t == "RAMB18E1":
                c["ramb18"] += 1
            elif t == "CARRY4":
                c["carry4"] += 1
            elif t == "MUXF7":
                c["muxf7"] += 1
            elif t == "MUXF8":
                c["muxf8"] += 1
            elif t in IGNORED_TYPES:
                pass
            elif c is total:
                other[t] += 1

    def shape(c):
        d = {k: c.get(k, 0) for k in ("lut", "lut_logic", "inv", "srl", "lutram", "ff", "dsp",
                                      "ramb36", "ramb18", "carry4", "muxf7", "muxf8")}
        if c.get("latch"):
            d["latch"] = c["latch"]
        d["bram_kb"] = c.get("ramb36", 0) * BRAM_KB["RAMB36E1"] + c.get("ramb18", 0) * BRAM_KB["RAMB18E1"]
        return d

    return shape(total), {u: shape(c) for u, c in per_unit.items()}, dict(types), dict(other)


class Timing:
    """Deepest combinational paths over the flattened netlist (see the module docstring)."""

    def __init__(self, flat):
        self.flat = flat
        self.driver = {}  # net bit -> (cell index, output port, bit index)
        self.sinks = []  # (cell index, port, net bit): timing end points
        self.unmodelled = Counter()
        for ci, (path, t, params, conns, dirs) in enumerate(flat.cells):
            for p, bits in conns.items():
                if dirs.get(p) == "output":
                    for i, b in enumerate(bits):
                        if isinstance(b, int):
                            self.driver[b] = (ci, p, i)
            for p, bits in conns.items():
                if dirs.get(p) == "input" and self._is_sink(ci, t, params, p):
                    for b in bits:
                        if isinstance(b, int):
                            self.sinks.append((ci, p, b))
            if not self._known(t):
                self.unmodelled[t] += 1

    @staticmethod
    def _known(t):
        return (t in LUT_TYPES or t in FF_TYPES or t in LATCH_TYPES or t in SRL_TYPES
                or t in LUTRAM_LUTS or t in BRAM_KB or t in MUXF_TYPES or t in IGNORED_TYPES
                or t in ("INV", "CARRY4", "DSP48E1"))

    # DSP48E1: which inputs reach P without a register, and whether P has an internal register
    # stage behind it (then P starts a path with one DSP stage of delay).
    @staticmethod
    def _dsp_info(params):
        used = dsp_registers_used(params)
        preg = "PREG" in used
        mreg = "MREG" in used
        comb = set()
        if not preg:
            if not ("AREG" in used or mreg):
                comb |= {"A", "ACIN"}
            if not ("BREG" in used or mreg):
                comb |= {"B", "BCIN"}
            if not (param_int(params, "DREG", 1) or param_int(params, "ADREG", 1) or mreg):
                comb.add("D")
            if not param_int(params, "CREG", 1):
                comb.add("C")
            comb |= {"PCIN", "CARRYCASCIN", "MULTSIGNIN"}
            for port, reg in (("CARRYIN", "CARRYINREG"), ("CARRYINSEL", "CARRYINSELREG"),
                              ("OPMODE", "OPMODEREG"), ("ALUMODE", "ALUMODEREG"),
                              ("INMODE", "INMODEREG")):
                if not param_int(params, reg, 1):
                    comb.add(port)
        registered_stage = preg or mreg or not (comb >= {"A", "B"})
        return comb, preg, registered_stage

    def _is_sink(self, ci, t, params, port):
        if t in LUT_TYPES or t in MUXF_TYPES or t in ("INV", "CARRY4", "BUFG"):
            return False
        if t == "DSP48E1":
            return port not in self._dsp_info(params)[0]
        if t in SRL_TYPES:
            return not port.startswith("A")
        return True  # FFs, BRAM, LUT RAM (write side), unknown cells

    @staticmethod
    def _lutram_read_port(port):
        return port.startswith("ADDR") or port.startswith("DPRA") or re.fullmatch(r"A\d*", port)

    def run(self, key, seed_inputs, seed_registers):
        """Arrival (counters, predecessor) per net bit; None where no path reaches it."""
        arrival = {}
        cells = self.flat.cells
        top_inputs = self.flat.top_inputs
        best = lambda a, b: a if b is None or (a is not None and key(a[0]) >= key(b[0])) else b

        def add(counters, inc):
            return tuple(x + y for x, y in zip(counters, inc))

        def comb_in(ci, ports, bit_limit=None):
            """The deepest arrival over the given input ports (bits up to bit_limit)."""
            conns = cells[ci][3]
            got = None
            for p in ports:
                bits = conns.get(p, [])
                if bit_limit is not None and p in ("S", "DI"):
                    bits = bits[:bit_limit + 1]
                for b in bits:
                    a = net(b)
                    if a is not None:
                        got = best((a[0], b), got)
            return got  # (counters, from net bit)

        def cell_out(ci, port, idx):
            path, t, params, conns, dirs = cells[ci]
            src = (ZERO, None) if seed_registers else None
            if t in LUT_TYPES:
                a = comb_in(ci, [p for p in conns if dirs.get(p) == "input"])
                return None if a is None else (add(a[0], (1, 0, 0, 0, 1)), a[1])
            if t == "INV":
                return comb_in(ci, ["I"])
            if t in MUXF_TYPES:
                a = comb_in(ci, ["I0", "I1", "S"])
                return None if a is None else (add(a[0], (0, 0, 1, 0, 1)), a[1])
            if t == "CARRY4":
                a = comb_in(ci, ["CI", "CYINIT", "S", "DI"], bit_limit=idx)
                return None if a is None else (add(a[0], (0, 1, 0, 0, 1)), a[1])
            if t == "DSP48E1":
                comb, preg, registered = self._dsp_info(params)
                if preg:
                    return src
                a = comb_in(ci, sorted(comb))
                base = ((0, 0, 0, 1, 1), None) if registered and seed_registers else None
                if a is not None:
                    a = (add(a[0], (0, 0, 0, 1, 1)), a[1])
                return best(a, base) if (a or base) else None
            if t in SRL_TYPES:
                a = comb_in(ci, [p for p in conns if p.startswith("A")]) if port == "Q" else None
                if a is not None:
                    a = (add(a[0], (1, 0, 0, 0, 1)), a[1])
                return best(a, src) if (a or src) else None
            if t in LUTRAM_LUTS:
                a = comb_in(ci, [p for p in conns if dirs.get(p) == "input" and self._lutram_read_port(p)])
                if a is not None:
                    a = (add(a[0], (1, 0, 0, 0, 1)), a[1])
                return best(a, src) if (a or src) else None
            return src  # FFs, BRAM, buffers, unknown cells: start points

        # Iterative depth-first evaluation (paths can be long; no recursion limit worries).
        def net(b):
            if not isinstance(b, int):
                return None
            if b in arrival:
                v = arrival[b]
                if v is IN_PROGRESS:
                    raise RuntimeError("combinational loop through net bit %d" % b)
                return v
            stack = [b]
            while stack:
                cur = stack[-1]
                if cur in arrival and arrival[cur] is not IN_PROGRESS:
                    stack.pop()
                    continue
                if cur in top_inputs or cur not in self.driver:
                    arrival[cur] = (ZERO, None) if (seed_inputs and cur in top_inputs) else None
                    stack.pop()
                    continue
                arrival[cur] = IN_PROGRESS
                ci, port, idx = self.driver[cur]
                pending = [x for x in self._fanin(ci, port, idx) if isinstance(x, int)
                           and x not in arrival]
                if pending:
                    stack.extend(pending)
                    continue
                for x in self._fanin(ci, port, idx):
                    if isinstance(x, int) and arrival.get(x) is IN_PROGRESS:
                        raise RuntimeError("combinational loop through %s" % ".".join(cells[ci][0]))
                arrival[cur] = cell_out(ci, port, idx)
                stack.pop()
            return arrival[b]

        class _InProgress:
            pass
        IN_PROGRESS = _InProgress()
        for b in list(self.driver):
            net(b)
        return arrival

    def _fanin(self, ci, port, idx):
        """Input net bits that can reach this output combinationally."""
        path, t, params, conns, dirs = self.flat.cells[ci]
        if t in LUT_TYPES or t == "INV" or t in MUXF_TYPES:
            return [b for p, bits in conns.items() if dirs.get(p) == "input" for b in bits]
        if t == "CARRY4":
            out = list(conns.get("CI", [])) + list(conns.get("CYINIT", []))
            out += conns.get("S", [])[:idx + 1] + conns.get("DI", [])[:idx + 1]
            return out
        if t == "DSP48E1":
            comb, preg, _ = self._dsp_info(params)
            return [] if preg else [b for p in comb for b in conns.get(p, [])]
        if t in SRL_TYPES:
            return [b for p, bits in conns.items() if p.startswith("A") for b in bits] if port == "Q" else []
        if t in LUTRAM_LUTS:
            return [b for p, bits in conns.items() if dirs.get(p) == "input" and self._lutram_read_port(p)
                    for b in bits]
        return []

    def trace(self, arrival, b):
        """The cells (type, hierarchical path) of the path ending at net bit b, from its start."""
        cells = []
        while b is not None and isinstance(b, int):
            a = arrival.get(b)
            if b not in self.driver:
                cells.append(("<input port>", ()))
                break
            ci = self.driver[b][0]
            cells.append((self.flat.cells[ci][1], self.flat.cells[ci][0]))
            b = a[1] if a is not None else None
        return list(reversed(cells))

    def worst(self, arrival, key, endpoints):
        """The deepest (counters, end description, net bit) over the end points."""
        top = None
        for desc, b in endpoints:
            a = arrival.get(b)
            if a is None:
                continue
            if top is None or key(a[0]) > key(top[0]):
                top = (a[0], desc, b)
        return top

    def describe(self, arrival, top):
        if top is None:
            return None
        counters, end, b = top
        cells = self.trace(arrival, b)
        units = []
        for t, path in cells + [end[0]]:
            u = unit_of(path) if path else "(port)"
            if u not in units:
                units.append(u)
        name = lambda t, path: "%s %s" % (t, "/".join(path)) if path else t
        return {"luts": counters[LUT], "carry4": counters[CARRY], "muxf": counters[MUXF],
                "dsp_stages": counters[DSP], "all_cells": counters[ALL],
                "start": name(*cells[0]) if cells else None,
                "end": name(*end[0]) + ("." + end[1] if end[1] else ""),
                "units": units, "cells": [name(*c) for c in cells]}


def timing(flat):
    tm = Timing(flat)
    cells = flat.cells
    reg_sinks = [(((cells[ci][1], cells[ci][0]), p), b) for ci, p, b in tm.sinks]
    out_sinks = [((("<output port>", ()), None), b) for b in sorted(flat.top_outputs)]
    lut_key = lambda c: (c[LUT], c[CARRY], c[ALL])
    all_key = lambda c: (c[ALL], c[LUT])
    carry_key = lambda c: (c[CARRY], c[LUT])
    dsp_key = lambda c: (c[DSP], c[LUT], c[CARRY])

    a_reg = tm.run(lut_key, seed_inputs=False, seed_registers=True)
    r2r = tm.worst(a_reg, lut_key, reg_sinks)
    r2o = tm.worst(a_reg, lut_key, out_sinks)
    a_all = tm.run(all_key, seed_inputs=False, seed_registers=True)
    r2r_all = tm.worst(a_all, all_key, reg_sinks)
    a_carry = tm.run(carry_key, seed_inputs=False, seed_registers=True)
    r2r_carry = tm.worst(a_carry, carry_key, reg_sinks)
    a_dsp = tm.run(dsp_key, seed_inputs=False, seed_registers=True)
    r2r_dsp = tm.worst(a_dsp, dsp_key, reg_sinks)
    if r2r_dsp is not None and r2r_dsp[0][DSP] == 0:
        r2r_dsp = None
    a_in = tm.run(lut_key, seed_inputs=True, seed_registers=False)
    i2r = tm.worst(a_in, lut_key, reg_sinks)
    i2o = tm.worst(a_in, lut_key, out_sinks)

    # Structural carry chains: CARRY4 cells linked CO[3] -> CI.
    carry_cells = [ci for ci, c in enumerate(cells) if c[1] == "CARRY4"]
    prev = {}
    for ci in carry_cells:
        b = cells[ci][3].get("CI", ["0"])[0]
        d = tm.driver.get(b) if isinstance(b, int) else None
        if d is not None and cells[d[0]][1] == "CARRY4":
            prev[ci] = d[0]
    longest_chain = 0
    memo = {}
    for ci in carry_cells:
        n, x, seen = 0, ci, []
        while x is not None and x not in memo:
            seen.append(x)
            x = prev.get(x)
        n = memo.get(x, 0) if x is not None else 0
        for y in reversed(seen):
            n += 1
            memo[y] = n
        longest_chain = max(longest_chain, memo[ci])

    dsp_regs = Counter()
    # Each register attribute: how many DSP48E1 use it (AREG/BREG count a cell whose A or B
    # input has at least one register stage), and each cell's combination of them.
    dsp_attrs = Counter()
    dsp_combos = Counter()
    for path, t, params, conns, dirs in cells:
        if t == "DSP48E1":
            comb, preg, registered = Timing._dsp_info(params)
            if preg:
                dsp_regs["output registered (PREG)"] += 1
            elif registered:
                dsp_regs["internal register, combinational output"] += 1
            else:
                dsp_regs["fully combinational"] += 1
            used = dsp_registers_used(params)
            for a in used:
                dsp_attrs[a] += 1
            dsp_combos["+".join(used) or "none"] += 1

    r2r_desc = tm.describe(a_reg, r2r)
    return {
        "logic_levels": r2r_desc["luts"] if r2r_desc else 0,
        "logic_path": r2r_desc,
        "logic_levels_all_cells": r2r_all[0][ALL] if r2r_all else 0,
        "logic_path_all_cells": tm.describe(a_all, r2r_all),
        "deepest_carry_path": tm.describe(a_carry, r2r_carry),
        "deepest_dsp_path": tm.describe(a_dsp, r2r_dsp),
        "longest_carry_chain_carry4": longest_chain,
        "io_paths": {
            "input_to_register_luts": i2r[0][LUT] if i2r else 0,
            "register_to_output_luts": r2o[0][LUT] if r2o else 0,
            "input_to_output_luts": i2o[0][LUT] if i2o else None,
        },
        "dsp_register_use": dict(dsp_regs),
        "dsp_registers": {"cells_with": {a: dsp_attrs.get(a, 0)
                                         for a in ("AREG", "BREG", "MREG", "PREG")},
                          "combinations": dict(sorted(dsp_combos.items()))},
        "unmodelled_cells": dict(tm.unmodelled),
    }


# Warnings that Yosys's own techmap libraries produce on any design: the 7-series block RAM
# templates (brams_xc7_map.v) wire wider address, data and enable vectors than RAMB36E1/RAMB18E1
# have (the cascade's extra address bit, the 64-bit ports of a cascaded pair), which the final
# hierarchy check trims.
RAMB_PORTS = ("ADDRARDADDR|ADDRBWRADDR|DIADI|DIBDI|DIPADIP|DIPBDIP|DOADO|DOBDO|DOPADOP|DOPBDOP"
              "|WEA|WEBWE|ADDRA|ADDRB|DIA|DIB|DOA|DOB|WEB")
LIBRARY_WARNINGS = [
    re.compile(r"^Resizing cell port \S+\.(%s) from \d+ bits to \d+ bits\.$" % RAMB_PORTS),
]


def warnings(log_path):
    """Yosys's warnings from the log, split into ours (everything not known to come from Yosys's
    own libraries) and the library's; ABC's internal chatter ("ABC: Warning: ...") is not
    Yosys's."""
    if not log_path:
        return None
    ours, library = [], 0
    lines = open(log_path, errors="replace").read().splitlines()
    pat = re.compile(r"^(?:(\S+?):(\d+): )?Warning: (.*)$")
    for i, line in enumerate(lines):
        m = pat.match(line)
        if not m:
            continue
        where, lineno, msg = m.groups()
        j = i + 1
        while j < len(lines) and lines[j].startswith(" ") and lines[j].strip():
            msg += " " + lines[j].strip()
            j += 1
        if any(p.match(msg) for p in LIBRARY_WARNINGS) or (where and "/share/yosys/" in where):
            library += 1
            continue
        ours.append(("%s:%s: " % (where, lineno) if where else "") + msg)
    # The same warning can appear once per derived module; keep one of each.
    return {"rtl": list(dict.fromkeys(ours)), "library_count": library}


def summarise(netlist, top, log_path):
    modules = json.load(open(netlist))["modules"]
    flat = Flat(modules, top)
    total, units, types, other = resources(flat)
    out = dict(total)
    out["units"] = units
    out["cell_types"] = dict(sorted(types.items()))
    out["other_cells"] = other
    out["utilisation_xc7z020_percent"] = {
        k: round(100.0 * total[k] / XC7Z020[k], 1) for k in ("lut", "ff", "dsp")
    }
    out["utilisation_xc7z020_percent"]["bram"] = round(
        100.0 * (total["ramb36"] + total["ramb18"] / 2) / XC7Z020["ramb36"], 1)
    out["parameters"] = {k: param_int({"v": v}, "v", v)
                         for k, v in modules[top].get("parameter_default_values", {}).items()}
    out["sanity"] = sanity(modules, top, units)
    out.update(timing(flat))
    w = warnings(log_path)
    if w is not None:
        out["warnings"] = w
    return out


def sanity(modules, top, units):
    """Symptoms of a unit synthesised away (as Yosys 0.23's DSP packing once did to the CORDIC):
    a top-level instance without cells, or with every output bit tied to a constant."""
    problems = []
    for cname, c in modules[top]["cells"].items():
        sub = modules.get(c["type"])
        if sub is None or sub.get("attributes", {}).get("blackbox"):
            continue
        if cname not in units:
            problems.append("%s has no cells left after synthesis" % cname)
            continue
        outs = [b for p in sub["ports"].values() if p["direction"] == "output" for b in p["bits"]]
        if outs and all(not isinstance(b, int) for b in outs):
            problems.append("every output of %s is a constant" % cname)
    return problems


UNIT_ORDER = ["u_axil", "u_registers", "u_stream", "u_cordic", "u_control", "u_points",
              "u_coordinate", "u_map_read", "u_gradient", "u_multiplier", "u_mac", "(top)"]


def text(r):
    """The human-readable summary of a report."""
    o = []
    o.append("%s, synth_xilinx -family xc7, config %s (%s; %.0f s, Yosys CPU %.0f s)" % (
        r.get("top"), r.get("config"), r.get("yosys_version"), r.get("seconds", 0),
        r.get("yosys_cpu_seconds", 0)))
    o.append("  RTL: %s" % r.get("rtl"))
    if r.get("overrides"):
        o.append("  overrides: " + " ".join("%s=%s" % kv for kv in r["overrides"].items()))
    u = r["utilisation_xc7z020_percent"]
    o.append("  LUT        %6d  (%4.1f%% of XC7Z020; LUT1-6 %d + INV %d + SRL %d + LUT RAM %d)" % (
        r["lut"], u["lut"], r["lut_logic"], r["inv"], r["srl"], r["lutram"]))
    o.append("  FF         %6d  (%4.1f%%)" % (r["ff"], u["ff"]))
    o.append("  DSP48E1    %6d  (%4.1f%%)" % (r["dsp"], u["dsp"]))
    o.append("  BRAM     %8.2f KB (%4.1f%%; RAMB36E1 %d x 4.5 KB + RAMB18E1 %d x 2.25 KB)" % (
        r["bram_kb"], u["bram"], r["ramb36"], r["ramb18"]))
    o.append("  CARRY4 %d, MUXF7 %d, MUXF8 %d" % (r["carry4"], r["muxf7"], r["muxf8"]))
    o.append("")
    o.append("  %-30s %6s %6s %4s %7s %6s %9s" % ("unit", "LUT", "FF", "DSP", "RAMB36", "RAMB18",
                                                  "BRAM KB"))
    units = r["units"]

    def order(name):  # the datapath's units sit in a generate block (g_paper_datapath.u_cordic)
        unit = name.rsplit(".", 1)[-1]
        return (UNIT_ORDER.index(unit) if unit in UNIT_ORDER else len(UNIT_ORDER), name)
    for name in sorted(units, key=order):
        x = units[name]
        if name == "(top)" and not any(x[k] for k in ("lut", "ff", "dsp", "ramb36", "ramb18")):
            continue
        o.append("  %-30s %6d %6d %4d %7d %6d %9.2f" % (name, x["lut"], x["ff"], x["dsp"],
                                                      x["ramb36"], x["ramb18"], x["bram_kb"]))
    o.append("")
    p = r["logic_path"]
    def path_line(label, p):
        if not p:
            return "  %s: none" % label
        return "  %s: %d LUT, %d CARRY4, %d MUXF, %d DSP stage(s); %s -> %s (%s)" % (
            label, p["luts"], p["carry4"], p["muxf"], p["dsp_stages"], p["start"].split(" ")[0],
            p["end"].split(" ")[0], ", ".join(p["units"]))
    o.append("  logic levels (register to register, LUTs only): %d" % r["logic_levels"])
    o.append(path_line("deepest LUT path", p))
    o.append("  Vivado-style levels (LUT, CARRY4, MUXF, DSP stage each 1): %d" % r["logic_levels_all_cells"])
    o.append(path_line("deepest all-cell path", r["logic_path_all_cells"]))
    o.append(path_line("deepest DSP path", r["deepest_dsp_path"]))
    o.append("  longest CARRY4 chain: %d cells; DSP48E1 registers: %s" % (
        r["longest_carry_chain_carry4"],
        ", ".join("%d %s" % (n, k) for k, n in sorted(r["dsp_register_use"].items())) or "none"))
    dr = r["dsp_registers"]
    o.append("  DSP48E1 by register attribute: %s; per cell: %s" % (
        ", ".join("%s %d" % kv for kv in dr["cells_with"].items()),
        ", ".join("%d %s" % (n, k) for k, n in dr["combinations"].items()) or "none"))
    io = r["io_paths"]
    o.append("  AXI ports (registered outside): input->register %d LUT, register->output %d LUT" % (
        io["input_to_register_luts"], io["register_to_output_luts"]))
    if r.get("unmodelled_cells"):
        o.append("  cells without a timing model (taken as registers): %s" % r["unmodelled_cells"])
    if r.get("other_cells"):
        o.append("  cells not counted above: %s" % r["other_cells"])
    for x in r.get("sanity", []):
        o.append("  SUSPECT NETLIST: " + x)
    w = r.get("warnings")
    if w is not None:
        o.append("")
        o.append("  Yosys warnings from our RTL: %d%s" % (len(w["rtl"]), ":" if w["rtl"] else ""))
        o.extend("    " + x for x in w["rtl"])
        o.append("  Yosys warnings from its own techmap libraries (BRAM port resizing): %d" % w["library_count"])
    return "\n".join(o) + "\n"


# iCE40 UP5K resources (nextpnr's names): logic cells, EBR, DSP, SPRAM, I/O (sg48 package).
UP5K = {"ICESTORM_LC": 5280, "ICESTORM_RAM": 30, "ICESTORM_DSP": 8, "ICESTORM_SPRAM": 4,
        "SB_IO": 39}


def read_times(path):
    try:
        wall, user, sys_ = open(path).read().split()[:3]
        return {"wall": float(wall), "cpu": round(float(user) + float(sys_), 2)}
    except (OSError, ValueError):
        return None


def ice40(args):
    """Report of scripts/synth-ice40.sh from the netlist and nextpnr's and icetime's outputs."""
    import os
    modules = json.load(open(args.netlist))["modules"]
    top = [n for n, m in modules.items() if m.get("attributes", {}).get("top")][0]
    cells = Counter(c["type"] for c in modules[top]["cells"].values())
    dff = sum(n for t, n in cells.items() if t.startswith("SB_DFF"))
    r = {"device": args.device, "package": args.package,
         "overrides": {k: int(v) for k, v in (x.split("=", 1) for x in args.override)},
         "soft_mul_units": args.soft_mul.split(),
         "lut_mapper": "abc9" if args.abc9 else "abc",
         "yosys": {"lut4": cells.get("SB_LUT4", 0), "carry": cells.get("SB_CARRY", 0), "dff": dff,
                   "ebr": cells.get("SB_RAM40_4K", 0), "spram": cells.get("SB_SPRAM256KA", 0),
                   "dsp": cells.get("SB_MAC16", 0), "cell_types": dict(sorted(cells.items()))},
         "yosys_version": args.yosys_version, "nextpnr_version": args.nextpnr_version,
         "rtl": args.rtl,
         "target_mhz": args.freq, "seed": args.seed}
    lut4, ebr, dsp, spram = r["yosys"]["lut4"], r["yosys"]["ebr"], r["yosys"]["dsp"], r["yosys"]["spram"]
    # SB_MAC16 register use (Yosys ice40_dsp packs them): input registers (A_REG, B_REG), the
    # multiplier's pipeline register (PIPELINE_16x16_MULT_REG1/2, TOP/BOT_8x8_MULT_REG), and the
    # output register (TOP/BOTOUTPUT_SELECT 1: the accumulator's register; 3: the product,
    # unregistered). A cell counts once per kind.
    mac = Counter()
    for c in modules[top]["cells"].values():
        if c["type"] != "SB_MAC16":
            continue
        p = c.get("parameters", {})
        kinds = []
        if param_int(p, "A_REG", 0) or param_int(p, "B_REG", 0):
            kinds.append("input")
        if any(param_int(p, k, 0) for k in ("PIPELINE_16x16_MULT_REG1", "PIPELINE_16x16_MULT_REG2",
                                            "TOP_8x8_MULT_REG", "BOT_8x8_MULT_REG")):
            kinds.append("pipeline")
        if param_int(p, "TOPOUTPUT_SELECT", 0) == 1 or param_int(p, "BOTOUTPUT_SELECT", 0) == 1:
            kinds.append("output")
        mac["+".join(kinds) or "none"] += 1
    r["yosys"]["sb_mac16_registers"] = dict(sorted(mac.items()))
    # What Yosys alone says (nextpnr packs a LUT4, its carry and a DFF into one logic cell, so
    # the logic cells lie between max(LUT4, DFF) and LUT4 + DFF).
    over = []
    for name, used, avail in (("LUT4", lut4, UP5K["ICESTORM_LC"]), ("DFF", dff, UP5K["ICESTORM_LC"]),
                              ("EBR", ebr, UP5K["ICESTORM_RAM"]), ("SB_MAC16", dsp, UP5K["ICESTORM_DSP"]),
                              ("SPRAM", spram, UP5K["ICESTORM_SPRAM"])):
        if used > avail:
            over.append("%s: %d needed, %d on the device" % (name, used, avail))
    r["over_capacity"] = over
    # A unit of the accelerator left without cells means a miscompiled netlist (see synth.sh).
    present = Counter()
    for name in modules[top]["cells"]:
        # (the datapath's units sit in the generate block g_paper_datapath)
        m = re.match(r"u_accel\.(?:g_\w+\.)?(u_\w+)\.", name)
        if m:
            present[m.group(1)] += 1
    expected = ["u_axil", "u_registers", "u_stream", "u_cordic", "u_control", "u_points",
                "u_coordinate", "u_map_read", "u_gradient", "u_multiplier", "u_mac"]
    r["sanity"] = ["%s has no cells left after synthesis" % u for u in expected if not present[u]]
    pnr_path = os.path.join(args.out, "pnr.json")
    log_path = os.path.join(args.out, "nextpnr.log")
    r["pnr"] = None
    if os.path.exists(pnr_path):
        pnr = json.load(open(pnr_path))
        util = {k: {"used": v["used"], "available": v["available"]}
                for k, v in pnr.get("utilization", {}).items() if v.get("used")}
        fmax = {k: round(v["achieved"], 2) for k, v in pnr.get("fmax", {}).items()}
        r["pnr"] = {"utilization": util, "fmax_mhz": fmax}
    errors = []
    cross, pair = {}, None
    if os.path.exists(log_path):
        for line in open(log_path, errors="replace"):
            if line.startswith("ERROR"):
                errors.append(line.strip())
            m = re.match(r"Info: Critical path report for (?:cross-domain path '([^']*)' -> '([^']*)'|clock)", line)
            if m:
                pair = (m.group(1), m.group(2))
            m = re.match(r"Info: ([0-9.]+) ns logic, ([0-9.]+) ns routing", line)
            if m and pair is not None:
                cross[pair] = round(float(m.group(1)) + float(m.group(2)), 2)
                pair = None
            m = re.match(r"(?:Info|Warning): Max frequency for clock\s+'([^']+)': ([0-9.]+) MHz", line)
            if m and r["pnr"] is not None:
                r["pnr"]["fmax_mhz"][m.group(1)] = float(m.group(2))  # the final (routed) figure
    r["nextpnr_errors"] = errors
    # nextpnr 0.4 (and icetime) give an unregistered SB_MAC16 the constant clock of its CLK pin:
    # a path through one is cut into register -> DSP input and DSP output -> register, and the
    # DSP's own multiply delay is counted nowhere. The worst halves bound the cut paths.
    into = max([v for (a, b), v in cross.items() if a and b and "PACKER_GND" in b] or [0])
    out_of = max([v for (a, b), v in cross.items() if a and b and "PACKER_GND" in a] or [0])
    r["unregistered_dsp_paths"] = None
    if into or out_of:
        r["unregistered_dsp_paths"] = {
            "worst_register_to_dsp_ns": into, "worst_dsp_to_register_ns": out_of,
            "sum_ns": round(into + out_of, 2),
            "note": "not in Fmax: a path through an SB_MAC16 takes at most sum_ns plus the DSP's "
                    "combinational multiply delay, which neither nextpnr 0.4 nor icetime models"}
    icetime = os.path.join(args.out, "icetime.txt")
    r["icetime_mhz"] = None
    if os.path.exists(icetime):
        m = re.search(r"Total path delay: ([0-9.]+) ns \(([0-9.]+) MHz\)", open(icetime).read())
        if m:
            r["icetime_mhz"] = float(m.group(2))
            r["icetime_ns"] = float(m.group(1))
    routed = os.path.exists(os.path.join(args.out, "nlocsm.asc")) and not errors
    r["fits"] = bool(routed and not over)
    fm = list((r["pnr"] or {}).get("fmax_mhz", {}).values())
    r["fmax_mhz"] = min(fm) if (fm and routed) else None
    r["lc"] = ((r["pnr"] or {}).get("utilization", {}).get("ICESTORM_LC") or {}).get("used")
    r["seconds"] = {"yosys": read_times(os.path.join(args.out, "yosys.time")),
                    "nextpnr": read_times(os.path.join(args.out, "nextpnr.time"))}
    json.dump(r, sys.stdout, indent=1)
    sys.stdout.write("\n")


def ice40_text(r):
    o = ["nlocsm_accel on iCE40 %s-%s (%s; %s)" % (r["device"].upper(), r["package"],
                                                   r["yosys_version"], r["nextpnr_version"])]
    o.append("  RTL: %s" % r.get("rtl"))
    o.append("  parameters: " + (" ".join("%s=%s" % kv for kv in r["overrides"].items()) or "the paper's (top defaults)"))
    o.append("  multipliers kept in LUTs: %s; LUT mapping: %s" % (
        " ".join(r["soft_mul_units"]) or "none (only constant ones)", r.get("lut_mapper")))
    for x in r.get("sanity", []):
        o.append("  SUSPECT NETLIST: " + x)
    y = r["yosys"]
    o.append("  Yosys: %d SB_LUT4, %d SB_CARRY, %d DFF, %d EBR (SB_RAM40_4K), %d SPRAM, %d SB_MAC16" % (
        y["lut4"], y["carry"], y["dff"], y["ebr"], y["spram"], y["dsp"]))
    if y.get("sb_mac16_registers"):
        o.append("  SB_MAC16 registers used: " + ", ".join(
            "%d %s" % (n, k) for k, n in y["sb_mac16_registers"].items()))
    for x in r["over_capacity"]:
        o.append("  DOES NOT FIT: " + x)
    if r["pnr"]:
        u = r["pnr"]["utilization"]
        o.append("  nextpnr: " + ", ".join("%s %d/%d" % (k, v["used"], v["available"]) for k, v in sorted(u.items())))
    for e in r["nextpnr_errors"]:
        o.append("  nextpnr: " + e)
    if r["fits"]:
        o.append("  Fmax after place and route: %.2f MHz (nextpnr, target %s MHz, seed %s)%s" % (
            r["fmax_mhz"], r["target_mhz"], r["seed"],
            "; icetime %.2f MHz" % r["icetime_mhz"] if r.get("icetime_mhz") else ""))
        d = r.get("unregistered_dsp_paths")
        if d:
            o.append("  not timed: paths through the unregistered SB_MAC16s, register -> DSP %.1f ns +"
                     " DSP -> register %.1f ns = %.1f ns plus the DSP's own multiply delay" % (
                         d["worst_register_to_dsp_ns"], d["worst_dsp_to_register_ns"], d["sum_ns"]))
            o.append("    (the clock above holds if that delay is below %.1f ns)" % (
                1000.0 / r["fmax_mhz"] - d["sum_ns"]))
    else:
        o.append("  does not fit the device")
    t = r["seconds"]
    o.append("  time: Yosys %s, nextpnr %s" % tuple(
        "%.0f s (CPU %.0f s)" % (x["wall"], x["cpu"]) if x else "-" for x in (t["yosys"], t["nextpnr"])))
    return "\n".join(o) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("analyse", help="netlist -> report JSON on stdout")
    a.add_argument("netlist")
    a.add_argument("--top", default="nlocsm_accel")
    a.add_argument("--log")
    a.add_argument("--config", default="custom")
    a.add_argument("--override", action="append", default=[], metavar="NAME=VALUE")
    a.add_argument("--yosys-version", default="")
    a.add_argument("--rtl", default="")
    a.add_argument("--yosys-seconds", type=float, default=0.0)
    a.add_argument("--yosys-cpu-seconds", type=float, default=0.0)
    t = sub.add_parser("text", help="report JSON -> summary text")
    t.add_argument("report")
    i = sub.add_parser("ice40", help="scripts/synth-ice40.sh outputs -> report JSON")
    i.add_argument("--netlist", required=True)
    i.add_argument("--out", required=True)
    i.add_argument("--override", action="append", default=[], metavar="NAME=VALUE")
    i.add_argument("--soft-mul", default="")
    i.add_argument("--abc9", default="")
    for k in ("yosys-version", "nextpnr-version", "device", "package", "freq", "seed", "rtl"):
        i.add_argument("--" + k, default="")
    it = sub.add_parser("ice40-text", help="iCE40 report JSON -> summary text")
    it.add_argument("report")
    args = ap.parse_args()
    if args.cmd == "ice40":
        ice40(args)
        return
    if args.cmd == "ice40-text":
        sys.stdout.write(ice40_text(json.load(open(args.report))))
        return
    if args.cmd == "text":
        sys.stdout.write(text(json.load(open(args.report))))
        return
    t0 = time.time()
    body = summarise(args.netlist, args.top, args.log)
    overrides = dict(x.split("=", 1) for x in args.override)
    head = {"config": args.config, "top": args.top,
            "overrides": {k: int(v) for k, v in overrides.items()},
            "lut": body["lut"], "ff": body["ff"], "dsp": body["dsp"], "bram_kb": body["bram_kb"],
            "logic_levels": body["logic_levels"], "ramb36": body["ramb36"],
            "ramb18": body["ramb18"], "carry4": body["carry4"],
            "yosys_version": args.yosys_version, "rtl": args.rtl,
            "yosys_seconds": round(args.yosys_seconds, 1),
            "yosys_cpu_seconds": round(args.yosys_cpu_seconds, 1)}
    head.update(body)
    head["report_seconds"] = round(time.time() - t0, 1)
    head["seconds"] = round(args.yosys_seconds + head["report_seconds"], 1)
    head["method"] = {
        "lut": "LUT1-6 + INV (Vivado folds INV into LUTs) + SRL16E/SRLC32E + LUT RAM (LUT as memory)",
        "ff": "FDRE + FDSE + FDCE + FDPE",
        "bram_kb": "RAMB36E1 x 4.5 KB + RAMB18E1 x 2.25 KB",
        "logic_levels": "most LUT1-6 on a register-to-register path of the flattened netlist; "
                        "FF, RAMB, SRL and registered DSP48E1 ports are end points; CARRY4, MUXF7/8 "
                        "and unregistered DSP stages are traversed but not counted (see logic_path); "
                        "INV counts 0",
    }
    json.dump(head, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
