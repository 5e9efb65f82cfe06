#!/usr/bin/python3
"""Techmap rules from Yosys's simple gate cells ($_AND_, $_MUX_, ...) to a Liberty library: each
gate becomes the smallest-area cell whose function has the same truth table (read from the
Liberty file, dont_use cells skipped). scripts/asic.sh --mapper direct maps with these instead of
ABC, whose mappings of this design Yosys 0.23 gets wrong: a one-to-one mapping keeps the netlist
the gate-level tests verified, so the gate-level frame can check it against the model.
  gate_cells.py LIBERTY OUT.v [EXCLUDE...]   (EXCLUDE: regular expressions on cell names not to
                                              use; writes the techmap file, a summary on stderr)
A gate without a cell of its own is built from two: a complemented gate and an inverter.
"""
import itertools
import re
import sys

# Yosys's simple cells: inputs in port order and the output's function of them.
GATES = {
    "$_BUF_": (["A"], lambda a: a),
    "$_NOT_": (["A"], lambda a: 1 - a),
    "$_AND_": (["A", "B"], lambda a, b: a & b),
    "$_NAND_": (["A", "B"], lambda a, b: 1 - (a & b)),
    "$_OR_": (["A", "B"], lambda a, b: a | b),
    "$_NOR_": (["A", "B"], lambda a, b: 1 - (a | b)),
    "$_XOR_": (["A", "B"], lambda a, b: a ^ b),
    "$_XNOR_": (["A", "B"], lambda a, b: 1 - (a ^ b)),
    "$_ANDNOT_": (["A", "B"], lambda a, b: a & (1 - b)),
    "$_ORNOT_": (["A", "B"], lambda a, b: a | (1 - b)),
    "$_MUX_": (["A", "B", "S"], lambda a, b, s: b if s else a),
    "$_NMUX_": (["A", "B", "S"], lambda a, b, s: 1 - (b if s else a)),
}


def tokens(text):
    return re.findall(r"[A-Za-z_][A-Za-z0-9_\[\]]*|[()!'&*|+^]|[01]", text)


class Expr:
    """A Liberty function (!, ', &, *, |, +, ^, juxtaposition as and) evaluated on pin values."""

    def __init__(self, text):
        self.t, self.i = tokens(text), 0
        self.tree = self.parse_or()
        if self.i != len(self.t):
            raise ValueError(f"cannot parse function '{text}'")

    def peek(self):
        return self.t[self.i] if self.i < len(self.t) else None

    def take(self):
        self.i += 1
        return self.t[self.i - 1]

    def parse_or(self):
        node = self.parse_xor()
        while self.peek() in ("|", "+"):
            self.take()
            node = ("or", node, self.parse_xor())
        return node

    def parse_xor(self):
        node = self.parse_and()
        while self.peek() == "^":
            self.take()
            node = ("xor", node, self.parse_and())
        return node

    def parse_and(self):
        node = self.parse_not()
        while self.peek() in ("&", "*") or (self.peek() not in (None, "|", "+", "^", ")")):
            if self.peek() in ("&", "*"):
                self.take()
            node = ("and", node, self.parse_not())
        return node

    def parse_not(self):
        if self.peek() == "!":
            self.take()
            node = ("not", self.parse_not())
        else:
            node = self.parse_atom()
        while self.peek() == "'":
            self.take()
            node = ("not", node)
        return node

    def parse_atom(self):
        tok = self.take()
        if tok == "(":
            node = self.parse_or()
            if self.take() != ")":
                raise ValueError("unbalanced parentheses")
            return node
        if tok in ("0", "1"):
            return ("const", int(tok))
        if tok is None or not re.match(r"[A-Za-z_]", tok):
            raise ValueError(f"unexpected '{tok}'")
        return ("pin", tok)

    def pins(self, node=None):
        node = node or self.tree
        if node[0] == "pin":
            return {node[1]}
        if node[0] == "const":
            return set()
        return set().union(*(self.pins(n) for n in node[1:]))

    def eval(self, values, node=None):
        node = node or self.tree
        kind = node[0]
        if kind == "pin":
            return values[node[1]]
        if kind == "const":
            return node[1]
        if kind == "not":
            return 1 - self.eval(values, node[1])
        a, b = self.eval(values, node[1]), self.eval(values, node[2])
        return a & b if kind == "and" else a | b if kind == "or" else a ^ b


# Gates made from another gate and an inverter when the library has no cell for them:
# (the other gate, whether its output is inverted, the input inverted or None).
COMPOSED = {
    "$_MUX_": ("$_NMUX_", True, None),
    "$_NMUX_": ("$_MUX_", True, None),
    "$_ANDNOT_": ("$_AND_", False, "B"),
    "$_ORNOT_": ("$_OR_", False, "B"),
    "$_NAND_": ("$_AND_", True, None),
    "$_NOR_": ("$_OR_", True, None),
    "$_XNOR_": ("$_XOR_", True, None),
}


def cells(path, exclude=()):
    """(name, area, inputs, output pin, function) of every usable single-output logic cell."""
    text = open(path).read()
    found = []
    for m in re.finditer(r'\n\s*cell\s*\(\s*"?([A-Za-z0-9_]+)"?\s*\)\s*\{', text):
        name, start = m.group(1), m.end()
        if any(re.search(p, name) for p in exclude):
            continue
        depth, i = 1, start
        while depth and i < len(text):
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        body = text[start:i]
        if re.search(r"dont_use\s*:\s*true", body) or re.search(r"\b(ff|latch|statetable)\s*\(", body):
            continue
        area = re.search(r"\barea\s*:\s*([0-9.eE+-]+)", body)
        pins = re.findall(r'\bpin\s*\(\s*"?([A-Za-z0-9_]+)"?\s*\)\s*\{(.*?)\n\s*\}', body, re.S)
        inputs = [p for p, b in pins if re.search(r"direction\s*:\s*\"?input", b)]
        outputs = [(p, b) for p, b in pins if re.search(r"direction\s*:\s*\"?output", b)]
        if not area or len(outputs) != 1:
            continue
        fn = re.search(r'\bfunction\s*:\s*"([^"]*)"', outputs[0][1])
        if not fn:
            continue
        try:
            expr = Expr(fn.group(1))
        except ValueError:
            continue
        if not expr.pins() <= set(inputs):
            continue
        found.append((name, float(area.group(1)), inputs, outputs[0][0], expr))
    return found


def best_cell(library, gate_inputs, fn):
    """The smallest cell equal to fn, and its input pins in the gate's input order."""
    best = None
    n = len(gate_inputs)
    for name, area, inputs, output, expr in library:
        if len(inputs) != n or (best and area >= best[1]):
            continue
        for order in itertools.permutations(inputs):
            if all(expr.eval(dict(zip(order, v))) == fn(*v)
                   for v in itertools.product((0, 1), repeat=n)):
                best = (name, area, list(order), output)
                break
    return best


def instance(cell, inputs, output, label):
    name, _, pins, out = cell
    ports = ", ".join(f".{p}({g})" for p, g in zip(pins, inputs)) + f", .{out}({output})"
    return f"  {name} {label} ({ports});\n"


def main():
    src, dst, exclude = sys.argv[1], sys.argv[2], sys.argv[3:]
    library = cells(src, exclude)
    found = {gate: best_cell(library, inputs, fn) for gate, (inputs, fn) in GATES.items()}
    rules, summary = [], []
    for gate, (inputs, fn) in GATES.items():
        header = (f"(* techmap_celltype = \"{gate}\" *)\nmodule map_{gate.strip('$_').lower()} "
                  f"({', '.join(inputs)}, Y);\n" + "".join(f"  input {g};\n" for g in inputs) +
                  "  output Y;\n")
        cell = found[gate]
        if cell:
            body = instance(cell, inputs, "Y", "_TECHMAP_REPLACE_")
            summary.append(f"{gate}: {cell[0]}")
        elif gate in COMPOSED and found[COMPOSED[gate][0]] and found["$_NOT_"]:
            other, invert_out, invert_in = COMPOSED[gate]
            inv, core = found["$_NOT_"], found[other]
            if invert_out:
                body = "  wire t;\n" + instance(core, inputs, "t", "core") + instance(inv, ["t"], "Y", "inv")
            else:
                body = (f"  wire n;\n" + instance(inv, [invert_in], "n", "inv") +
                        instance(core, [g if g != invert_in else "n" for g in inputs], "Y", "core"))
            summary.append(f"{gate}: {core[0]} + {inv[0]}")
        else:
            summary.append(f"{gate}: none")
            continue
        rules.append(header + body + "endmodule\n")
    with open(dst, "w") as out:
        out.write("// generated by asic/gate_cells.py from " + src + "\n" + "\n".join(rules))
    print("gate_cells: " + "; ".join(summary), file=sys.stderr)
    # Every gate must have a rule: one left unmapped would stay a Yosys cell in the netlist.
    if any(s.endswith("none") for s in summary):
        sys.exit(1)


if __name__ == "__main__":
    main()
