# mint-replay: a setdest file and a BonnMotion file drive two robots; both
# reach every waypoint; a bad file is rejected before the run with its line.
source [file join [file dirname [info script]] testlib.tcl]
set here [file dirname [info script]]
wireless-scenario 2
mint-testbed [file join $here testbed-test.yaml]
$node_(0) mint-attach r0
$node_(1) mint-attach r1
set bad [open bad.movements w]
puts $bad "0.0 900.0 800.0 5.0 1e6 800.0"
close $bad
check-error {mint-replay bad.movements -format bonnmotion} {mint-replay: bad.movements:1: mint-move: x 1e6 is outside the arena*}
check-error {mint-replay nothing-here.txt} {mint-replay: cannot read movement file "nothing-here.txt"}

# The setdest file: to the initial position at 0, then two legs.
check {[mint-replay [file join $here replay.setdest]] == 3} "three moves from the setdest file"
# BonnMotion for node 1 (array index 0 of a one-node array).
set bm(0) $node_(1)
check {[mint-replay [file join $here replay.movements] -format bonnmotion -nodes bm] == 2} "two moves from the BonnMotion file"

set results {}
proc done {node args} { global results ns; lappend results [list [$ns now] $node {*}$args] }
$node_(0) mint-on-arrival "done 0"
$node_(1) mint-on-arrival "done 1"
$ns at 40 {
    set n0 [lsearch -all -inline -index 1 $results 0]
    set n1 [lsearch -all -inline -index 1 $results 1]
    check {[llength $n0] >= 2} "node 0 completed its moves: $n0"
    lassign [lindex $n0 end] t node id result x y
    check {$result eq "arrived" && hypot($x - 400, $y - 300) < 8} "node 0 ends at the last setdest waypoint: $x $y"
    lassign [lindex $n1 end] t node id result x y
    check {$result eq "arrived" && hypot($x - 700, $y - 800) < 8} "node 1 ends at the last BonnMotion waypoint: $x $y"
    puts "replay: ok"
    exit 0
}
$ns run
