#!/usr/bin/env bash
# Reproducer: Yosys 0.23's ABC maps rtl/matrix_mac.sv wrongly with "strash; map" (abc -fast's
# script is strash; dretime; map), after a generic flow with synth_xilinx's map_dsp split of the
# multiplies (mul2dsp into 25x18 signed pieces, then gates). The same
# techmapped netlist through ABC's default script is equivalent to the RTL. It reproduced when
# written (57,645 differing words); since fx_mul is a module of its own (the same logic)
# it prints bad=0 with -fast too: the fault depends on the netlist's structure.
# usage: scripts/repro/abc-map.sh [ABC_COMMAND]   (default: "abc -fast"; try "abc")
set -euo pipefail
cd "$(dirname "$0")/../.."
abc_cmd=${1:-abc -fast}
dir=$(mktemp -d)
R=$PWD/rtl
srcs=("$R/matrix_mac.sv" "$R/fx_mul.sv" "$R/fx_rescale.sv" "$R/fx_add_sat.sv" "$R/fx_sat.sv" "$R/delay_line.sv")
cat >"$dir/flow.ys" <<YS
read_verilog -sv ${srcs[*]}
hierarchy -check -top matrix_mac
proc; flatten; tribuf -logic; deminout; opt_expr; opt_clean; check
opt -nodffe -nosdff; fsm; opt; wreduce; peepopt; opt_clean
memory_dff
select -set mul_var_a t:\$mul %ci1:+[A] t:\$mul %d %co1:+[A] t:\$mul %i
select -set mul_var_b t:\$mul %ci1:+[B] t:\$mul %d %co1:+[B] t:\$mul %i
chtype -set \$__soft_mul t:\$mul @mul_var_a @mul_var_b %i %d
techmap -map +/mul2dsp.v -D DSP_A_MAXWIDTH=25 -D DSP_B_MAXWIDTH=18 -D DSP_A_MAXWIDTH_PARTIAL=18 -D DSP_A_MINWIDTH=2 -D DSP_B_MINWIDTH=2 -D DSP_Y_MINWIDTH=9 -D DSP_SIGNEDONLY=1 -D DSP_NAME=\$__MUL25X18
select a:mul2dsp; setattr -unset mul2dsp; opt_expr -fine; wreduce; select -clear
chtype -set \$mul t:\$__soft_mul
chtype -set \$mul t:\$__MUL25X18
alumacc; share; opt; memory -nomap; opt_clean
opt -fast -full; opt -full; techmap; opt -fast; $abc_cmd; opt -fast
rename matrix_mac mm_net
write_verilog -noattr $dir/mm_net.v
YS
yosys -q -l "$dir/yosys.log" -s "$dir/flow.ys" >/dev/null
verilator --binary -Wno-fatal -Wno-lint -Wno-style -Wno-UNOPTFLAT --x-initial unique \
  --top-module tb -Mdir "$dir/obj" scripts/repro/abc_map_matrix_mac_tb.sv "$dir/mm_net.v" \
  "${srcs[@]}" >"$dir/verilator.log" 2>&1
"$dir/obj/Vtb" | grep -v finish
echo "($abc_cmd; files in $dir)"
