# Two robots crossing each other's paths with mint-move: both arrive, and the
# trace never shows them closer than a Roomba's diameter (13.4 in = 107.2 m).
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 2
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0   ;# starts at (20, 20) in, facing +x
$node_(1) mint-attach r1   ;# starts at (124, 100) in, facing -x

set results {}
proc done {node id result x y} { global results ns; lappend results [list $node $result [$ns now]] }
$node_(0) mint-on-arrival "done 0"
$node_(1) mint-on-arrival "done 1"
# Diagonals of the same box, started together: they meet in the middle.
$ns at 1.0 "$node_(0) mint-move 992 800 60; $node_(1) mint-move 160 160 60"

proc finish {} {
    global results
    check {[llength $results] == 2} "both moves ended: $results"
    foreach r $results { check {[lindex $r 1] eq "arrived"} "arrived: $r" }
    # Pair the two nodes' M lines by time.
    foreach m [trace-moves 0] { set p0([lindex $m 0]) [lrange $m 1 2] }
    set closest 1e9
    set compared 0
    foreach m [trace-moves 1] {
        set t [lindex $m 0]
        if {![info exists p0($t)]} { continue }
        lassign $p0($t) x0 y0
        lassign [lrange $m 1 2] x1 y1
        set d [expr {hypot($x0 - $x1, $y0 - $y1)}]
        if {$d < $closest} { set closest $d; set when $t }
        incr compared
    }
    check {$compared > 200} "compared $compared common times"
    check {$closest >= 107.2} "closest approach [format %.1f $closest] m at $when s (robot diameter 107.2 m)"
    puts "two_robots_cross: ok, closest approach [format %.1f $closest] m = [format %.2f [expr {$closest / 8}]] in at $when s"
    exit 0
}
$ns at 60.0 finish
$ns run
