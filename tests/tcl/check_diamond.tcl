# Checks the outputs of examples/diamond.tcl (run in its output directory).
proc fail {msg} { puts stderr "FAIL: $msg"; exit 1 }
set f [open mint.jsonl r]
set arrived 0
set last_pose {}
while {[gets $f line] >= 0} {
    if {[string match {*"type":"outcome"*} $line]} {
        if {![string match {*"arrived":true*} $line]} { fail "a diamond edge did not arrive: $line" }
        incr arrived
    }
    if {[string match {*"type":"pose"*} $line] && [string match {*"robot":"r0"*} $line]} { set last_pose $line }
}
close $f
if {$arrived != 4} { fail "expected 4 arrived edges, got $arrived" }
regexp {"x_in":([-0-9.]+)} $last_pose -> x
regexp {"y_in":([-0-9.]+)} $last_pose -> y
if {hypot($x - 11, $y - 14) > 0.5} { fail "r0 ends at ($x, $y) in, not back at its start (11, 14)" }

# The trace: node 0's M lines, and CBR packets delivered to node 2.
set f [open trace.tr r]
set moves 0; set sent 0; set received 0; set relayed 0
while {[gets $f line] >= 0} {
    if {[string match {M * 0 (*} $line]} { incr moves }
    if {[regexp {^s .* _0_ AGT .* cbr } $line]} { incr sent }
    if {[regexp {^r .* _2_ AGT .* cbr } $line]} { incr received }
    if {[regexp {^f .* _1_ RTR .* cbr } $line]} { incr relayed }
}
close $f
if {$moves < 500} { fail "only $moves M lines for node 0" }
if {$sent < 300 || $received == 0} { fail "CBR traffic: $sent sent, $received received" }
if {$relayed == 0} { fail "no CBR packet was relayed by node 1 (AODV) at the far corner" }
puts "diamond: 4 edges arrived, back at ($x, $y) in; $moves M lines; CBR $received/$sent delivered, $relayed relayed by node 1"
