#!/usr/bin/env bash
# CI's synthesis step: scripts/synth.sh on each configuration, each held to 5 LUT levels (its
# logic_levels) and the paper configuration (and paper-dma, with the read master) to the paper's
# Table 3 (4142 LUT, 3193 FF, 19 DSP, 297 KB BRAM), then the iCE40 UP5K build
# (scripts/synth-ice40.sh), which must fit and route. Prints one line per configuration, and one
# per check it fails.
#   scripts/check-synth.sh [--no-ice40]
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out/synth
status=0
# The configurations marked "synth" in rtl/configurations.txt.
for config in $(awk '!/^#/ && $3 == "synth" { print $1 }' rtl/configurations.txt); do
  scripts/synth.sh --config "$config" --json >"out/synth/$config.json"
  /usr/bin/python3 - "$config" "out/synth/$config.json" <<'PY' || status=1
import json, sys
name, path = sys.argv[1], sys.argv[2]
r = json.load(open(path))
status = 0
print(f"check-synth: {name}: {r['lut']} LUT, {r['ff']} FF, {r['dsp']} DSP48E1, "
      f"{r['bram_kb']} KB BRAM, {r['logic_levels']} LUT levels, {r['seconds']:.0f} s")
# The clock proxy (synth.sh --help): no register-to-register path of more than 5 LUT levels in
# any configuration, so that a deeper one cannot come in unnoticed.
max_levels = 5
if r["logic_levels"] > max_levels:
    p = r.get("logic_path") or {}
    print(f"check-synth: the {name} configuration has {r['logic_levels']} LUT levels > {max_levels}: "
          f"{p.get('luts')} LUT, {p.get('carry4')} CARRY4, {p.get('muxf')} MUXF through "
          f"{', '.join(p.get('units', []))} (out/synth/{name}/report.json: logic_path)")
    status = 1
# Table 3 counts the accelerator and its AXI DMA: the paper configuration alone, and with its
# read master in place of the DMA (paper-dma, like for like), must stay within it.
if name in ("paper", "paper-dma"):
    table3 = {"lut": 4142, "ff": 3193, "dsp": 19, "bram_kb": 297}
    over = [f"{k} {r[k]} > {v}" for k, v in table3.items() if r[k] > v]
    if over:
        print(f"check-synth: the {name} configuration exceeds Table 3: " + ", ".join(over))
        status = 1
# The whole-match configuration must fit the Zynq-7020 (issue 21's device).
if name == "wide":
    zynq = {"lut": 53200, "ff": 106400, "dsp": 220, "ramb36": 140}
    over = [f"{k} {r[k]} > {v}" for k, v in zynq.items() if r[k] > v]
    if over:
        print(f"check-synth: the {name} configuration does not fit the XC7Z020: " + ", ".join(over))
        status = 1
sys.exit(status)
PY
done
if [ "${1:-}" != "--no-ice40" ]; then
  if scripts/synth-ice40.sh --json >out/synth/ice40.json; then
    /usr/bin/python3 -c 'import json, sys
r = json.load(open(sys.argv[1]))
print("check-synth: iCE40 UP5K: fits, routes, Fmax %s MHz" % r.get("fmax_mhz"))' out/synth/ice40.json
  else
    echo "check-synth: the iCE40 UP5K build does not fit or route" >&2
    status=1
  fi
fi
exit $status
