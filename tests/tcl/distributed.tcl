# The distributed set-up (run by distributed.sh against the daemons of
# examples/testbed-distributed.yaml): two robots moved at once, each from a
# camera of one server into a camera of the other or across a server's
# cameras, both arrive where sent, tracked by SIFT all the way.
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 2
mint-testbed [file join [file dirname [info script]] testbed-distributed.yaml]
$node_(0) mint-attach r0   ;# (11, 14) in, facing +x: under cam0 (server A)
$node_(1) mint-attach r1   ;# (100, 60) in, facing +y: under cam2 (server A)
check {hypot([$node_(0) set X_] - 88.0, [$node_(0) set Y_] - 112.0) < 0.8} "r0 seen at its start (88, 112) m: [$node_(0) set X_] [$node_(0) set Y_]"

set results {}
proc done {node id result x y} { global results ns; lappend results [list $node $result $x $y [$ns now]] }
$node_(0) mint-on-arrival "done 0"
$node_(1) mint-on-arrival "done 1"
# r0 along +x to (60, 14) in: from cam0 into cam1, both on server A.
# r1 along +y to (100, 96) in: from cam2 (server A) into cam5 (server B).
$ns at 1.0 "$node_(0) mint-move 480 112 60; $node_(1) mint-move 800 768 60"

proc finish {} {
    global results node_
    check {[llength $results] == 2} "both moves ended: $results"
    foreach r $results {
        lassign $r node result x y t
        check {$result eq "arrived"} "node $node arrived: $r"
    }
    check {hypot([$node_(0) set X_] - 480, [$node_(0) set Y_] - 112) < 8.0} "r0 within 1 in of (480, 112) m: [$node_(0) mint-position]"
    check {hypot([$node_(1) set X_] - 800, [$node_(1) set Y_] - 768) < 8.0} "r1 within 1 in of (800, 768) m: [$node_(1) mint-position]"
    set poses [jsonl-records pose]
    check {[llength $poses] > 200} "pose records ([llength $poses])"
    foreach p $poses {
        check {[dict get $p source] eq "sift"} "every pose from the camera tracker: $p"
    }
    set outcomes [jsonl-records outcome]
    check {[llength $outcomes] == 2} "two outcome records: $outcomes"
    foreach o $outcomes { check {[dict get $o arrived] eq "true"} "outcome: $o" }
    puts "distributed: ok ([llength $poses] sift poses; $results)"
    exit 0
}
$ns at 20.0 finish
$ns run
