# OpenSTA 2.0.17: power of the flattened netlist with the switching activity of the gate-level
# frame (scripts/asic.sh step 4). Environment as sta_timing.tcl, plus ASIC_TOGGLES (the harness's
# counts: "clocks N", "net NAME BIT TOGGLES HIGH_CLOCKS") and ASIC_POWER_REPORT
# (report_power's file).
# 2.0.17: set_power_activity -pins fails (a misspelt variable in its Tcl), read_vcd/read_saif do
# not exist; sta::set_power_pin_activity works after a first power computation and is not
# propagated through cells nor along a net, so it is set on every pin of every net. Its activity
# is in transitions per clock period (a flop's pins set to 0.1 give exactly the default power,
# set to 1.0 ten times its switching power; 1e7 gives 9 W: not per second), so the counts are
# divided by the frame's clocks.
foreach lib $env(ASIC_LIBS) { read_liberty $lib }
read_verilog $env(ASIC_NETLIST)
link_design $env(ASIC_TOP)
read_sdc $env(ASIC_SDC)
set corner [sta::cmd_corner]
sta::design_power $corner
set period [expr [lindex [get_property [get_clocks clk] period] 0]]
set f [open $env(ASIC_TOGGLES)]
set clocks 1
set nets 0; set matched 0; set pins 0
while {[gets $f line] >= 0} {
  set w [split $line " "]
  if {[lindex $w 0] eq "clocks"} { set clocks [lindex $w 1]; continue }
  if {[lindex $w 0] ne "net"} continue
  incr nets
  set name [lindex $w 1]
  set bit [lindex $w 2]
  if {$bit >= 0} { set name "$name\[$bit\]" }
  set net [get_nets -quiet $name]
  if {$net eq ""} continue
  incr matched
  # Transitions per clock period, and the fraction of clocks the bit is high.
  set activity [expr {double([lindex $w 3]) / $clocks}]
  set duty [expr {double([lindex $w 4]) / $clocks}]
  # Every pin of the net: the driver's activity gives the net's switching power, but a cell's
  # internal power is looked up with the activity of its own input pins, which OpenSTA does not
  # take from the driver's user activity (tested on a flop, an inverter and a buffer).
  foreach pin [get_pins -quiet -of_objects $net] {
    sta::set_power_pin_activity $pin $activity $duty
    incr pins
  }
}
close $f
puts "activity nets $nets matched $matched pins $pins clocks $clocks"
set p [sta::design_power $corner]
puts "power_total internal [lindex $p 0] switching [lindex $p 1] leakage [lindex $p 2] total [lindex $p 3]"
report_power > $env(ASIC_POWER_REPORT)
