# realtime.tcl — the diamond (examples/diamond.tcl) under ns-2's RealTime
# scheduler.
#
# The same experiment, but ns-2 runs on the wall clock and the virtual
# testbed on its own thread, paced by the wall clock as hardware would be:
# each tracked pose reaches the simulation through a descriptor that wakes
# ns's scheduler, and mint.jsonl records every pose's lag from capture to
# the simulation ("lag_ms") with a cumulative "lag" summary every 5 s.
#
#   ./mint run examples/realtime.tcl        -> out/realtime/  (takes 90 s)
#
# What it must show: what the diamond shows (four edges arrived, node 0
# back at its start), the simulation clock keeping up with the wall clock,
# and the lag of every pose measured.
set mint_real_time 1
source [file join [file dirname [info script]] diamond.tcl]
