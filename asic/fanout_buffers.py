#!/usr/bin/python3
"""Buffer trees on the high-fanout nets of a flat Yosys JSON netlist (scripts/asic.sh, --mapper
direct). One-to-one mapping leaves each strobe on the gate that computes it: a write enable
that reaches a thousand flip-flops' multiplexers is one or2_1 driving 2 pF. ABC buffers and sizes
such nets; without ABC this does the buffering: the sinks of every net with more than FANOUT
of them are split into groups of at most FANOUT, each driven by one BUFFER cell, repeated until
the driver itself sees at most FANOUT inputs. The clock is left alone (OpenSTA takes it ideal).

  fanout_buffers.py IN.json OUT.json --top TOP --buffer CELL:IN:OUT [--fanout N] [--skip PORT]

Writes OUT.json (read it back with read_json) and prints a JSON summary: nets buffered,
buffers added, the largest fanout before.
"""
import argparse
import json
from collections import defaultdict


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--top", required=True)
    ap.add_argument("--buffer", required=True, help="CELL:INPUT_PIN:OUTPUT_PIN")
    ap.add_argument("--fanout", type=int, default=12)
    ap.add_argument("--skip", action="append", default=[], help="a top port not to buffer")
    a = ap.parse_args()
    cell_type, pin_in, pin_out = a.buffer.split(":")
    design = json.load(open(a.src))
    top = design["modules"][a.top]
    cells = top["cells"]
    skip = {b for p in a.skip for b in top["ports"][p]["bits"]}

    # Sinks per net bit: (cell, pin, index) for every input pin connection.
    sinks = defaultdict(list)
    for name, c in cells.items():
        dirs = c.get("port_directions", {})
        for pin, bits in c["connections"].items():
            if pin not in dirs:
                raise SystemExit(f"fanout_buffers: {name} ({c['type']}) has no direction for {pin}")
            if dirs[pin] == "input":
                for k, b in enumerate(bits):
                    if isinstance(b, int):
                        sinks[b].append((name, pin, k))
    # New nets take bit numbers above every one in use (net names cover the ports' bits).
    next_bit = 1 + max(b for n in top["netnames"].values() for b in n["bits"] if isinstance(b, int))
    # Constants (hilomap's single tie cell drives them as a net; without tie cells they are
    # "0"/"1" strings and need no buffer).
    before = max((len(s) for s in sinks.values()), default=0)
    buffered, added = 0, 0
    for bit in list(sinks):
        group = sinks[bit]
        if len(group) <= a.fanout or bit in skip:
            continue
        buffered += 1
        level = 0
        while len(group) > a.fanout:
            parents = []
            for i in range(0, len(group), a.fanout):
                out_bit = next_bit
                next_bit += 1
                name = f"fanout_buf_{bit}_{level}_{i // a.fanout}"
                for cell, pin, k in group[i:i + a.fanout]:
                    cells[cell]["connections"][pin][k] = out_bit
                cells[name] = {"hide_name": 0, "type": cell_type, "parameters": {}, "attributes": {},
                               "port_directions": {pin_in: "input", pin_out: "output"},
                               "connections": {pin_in: [bit], pin_out: [out_bit]}}
                top["netnames"][name + "_out"] = {"hide_name": 0, "bits": [out_bit], "attributes": {}}
                parents.append((name, pin_in, 0))
                added += 1
            group = parents
            level += 1
    json.dump(design, open(a.dst, "w"))
    print(json.dumps({"buffer": cell_type, "fanout_limit": a.fanout, "nets_buffered": buffered,
                      "buffers": added, "largest_fanout_before": before}))


if __name__ == "__main__":
    main()
